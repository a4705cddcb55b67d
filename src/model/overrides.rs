//! Parameter overrides from the command line: `--set key=value`, repeatable, for every field of
//! [`ModelParams`].
//!
//! An override goes through the very path of a config file: the parameters so far are written
//! as a TOML table, the key is set to the value, and the table is read back as a
//! [`ModelParams`] (serde, `deny_unknown_fields`) and checked by [`ModelParams::validate`]. An
//! unknown key or a value of the wrong type is therefore refused with the message a config file
//! would get, and a value out of range with the same [`ParamsError::Invalid`].
//!
//! The value is read as a TOML value (`0.01`, `800`, `true`, `"gradient"`); a bare word that is
//! no TOML value (`gradient`, `segment-sum`, `scale:300`) is taken as a string. The key may be
//! written with `-` for `_` (`contact-form=gradient`). Later overrides of the same key win.

use crate::model::params::{ModelParams, ParamsError};
use std::fmt;
use std::str::FromStr;

/// One `key=value` of `--set`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The field name, with `-` read as `_`.
    pub key: String,
    /// The value as a TOML value.
    pub value: toml::Value,
    /// The value as typed (trimmed).
    pub text: String,
}

impl fmt::Display for Override {
    /// `key=value` as typed, the form recorded in `run.toml`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, self.text)
    }
}

fn bad(text: &str, message: impl Into<String>) -> ParamsError {
    ParamsError::BadOverride {
        text: text.to_string(),
        message: message.into(),
    }
}

/// Reads `text` as one TOML value, or as a string if it is none.
///
/// ```
/// use restitution::model::overrides::toml_value;
/// assert_eq!(toml_value("0.01"), toml::Value::Float(0.01));
/// assert_eq!(toml_value("800"), toml::Value::Integer(800));
/// assert_eq!(toml_value("scale:300"), toml::Value::String("scale:300".into()));
/// assert_eq!(toml_value("\"gradient\""), toml::Value::String("gradient".into()));
/// ```
pub fn toml_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .filter(|t| t.len() == 1)
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

impl FromStr for Override {
    type Err = ParamsError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (key, value) = s
            .split_once('=')
            .ok_or_else(|| bad(s, "expected key=value, e.g. roughness=0.01"))?;
        let key = key.trim().replace('-', "_");
        let text = value.trim().to_string();
        if key.is_empty() {
            return Err(bad(s, "the key is empty"));
        }
        if text.is_empty() {
            return Err(bad(s, "the value is empty"));
        }
        Ok(Self {
            value: toml_value(&text),
            key,
            text,
        })
    }
}

/// Parses every `--set` text.
pub fn parse_overrides(texts: &[String]) -> Result<Vec<Override>, ParamsError> {
    texts.iter().map(|t| t.parse()).collect()
}

/// Reads a TOML table as parameters, as a config file is read (fields it omits keep the paper's
/// values); `origin` names the table in the error. Not validated.
pub fn params_from_table(table: toml::Table, origin: &str) -> Result<ModelParams, ParamsError> {
    toml::Value::Table(table)
        .try_into::<ModelParams>()
        .map_err(|e| ParamsError::Malformed {
            path: origin.to_string(),
            message: e.message().to_string(),
        })
}

impl ModelParams {
    /// These parameters with `overrides` applied in order, each read as a config file's line
    /// would be, then validated.
    ///
    /// ```
    /// use restitution::model::params::{ContactForm, ModelParams};
    /// use restitution::model::overrides::parse_overrides;
    /// let set = parse_overrides(&["contact_form=gradient".into(), "roughness=0.01".into()]).unwrap();
    /// let p = ModelParams::default().with_overrides(&set).unwrap();
    /// assert_eq!((p.contact_form, p.roughness), (ContactForm::Gradient, 0.01));
    /// let bad = parse_overrides(&["roughness=abc".into()]).unwrap();
    /// assert!(ModelParams::default().with_overrides(&bad).is_err());
    /// ```
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<ModelParams, ParamsError> {
        let mut params = self.clone();
        for o in overrides {
            let toml::Value::Table(mut table) =
                toml::Value::try_from(&params).expect("parameters serialise")
            else {
                unreachable!("parameters serialise as a table")
            };
            table.insert(o.key.clone(), o.value.clone());
            params = toml::Value::Table(table)
                .try_into::<ModelParams>()
                .map_err(|e| bad(&o.to_string(), e.message()))?;
        }
        params.validate()?;
        Ok(params)
    }
}

/// The overrides as recorded in a run's spec: `key=value`, one a string.
pub fn recorded(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(Override::to_string).collect()
}
