//! Spring orientation: which end of each spring is its first point, so that the spring pass
//! writes forward and the point pass gathers a bounded number of incoming slots.

/// Directions of the springs `pairs` among points lo..hi: true where a spring's second point is
/// to be its first. Minimises K, the largest number of springs that a point is first in.
///
/// Greedy start (each spring from the end that is first in fewer so far), then, for the target
/// T = ⌈m/n⌉ (no orientation does better), every point first in more than T springs hands one
/// on along a directed path to a point first in fewer than T. Where no such path exists, the
/// points reachable from there hold more than T springs each on average, so no orientation
/// reaches T (Hakimi, 1965): T grows by one. A planar network ends at T ≤ 3.
pub(super) fn orient(pairs: &[[u32; 2]], lo: usize, hi: usize) -> Vec<bool> {
    let n = hi - lo;
    let mut flip = vec![false; pairs.len()];
    if n == 0 {
        return flip;
    }
    let mut touching: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut out = vec![0usize; n];
    for (s, &[a, b]) in pairs.iter().enumerate() {
        let (a, b) = (a as usize - lo, b as usize - lo);
        touching[a].push(s as u32);
        touching[b].push(s as u32);
        flip[s] = out[b] < out[a];
        out[if flip[s] { b } else { a }] += 1;
    }
    let first = |s: usize, flip: &[bool]| {
        let [a, b] = pairs[s];
        let (a, b) = (a as usize - lo, b as usize - lo);
        if flip[s] {
            (b, a)
        } else {
            (a, b)
        }
    };
    let mut target = pairs.len().div_ceil(n);
    let mut parent: Vec<u32> = vec![u32::MAX; n];
    let mut seen: Vec<usize> = vec![0; n];
    let mut queue = Vec::with_capacity(n);
    let mut round = 0;
    let mut v = 0;
    while v < n {
        if out[v] <= target {
            v += 1;
            continue;
        }
        // Breadth-first search along springs directed away from v for a point below target.
        round += 1;
        queue.clear();
        queue.push(v);
        seen[v] = round;
        let mut found = None;
        let mut head = 0;
        'search: while head < queue.len() {
            let u = queue[head];
            head += 1;
            for &s in &touching[u] {
                let (a, b) = first(s as usize, &flip);
                if a != u || seen[b] == round {
                    continue;
                }
                seen[b] = round;
                parent[b] = s;
                if out[b] < target {
                    found = Some(b);
                    break 'search;
                }
                queue.push(b);
            }
        }
        match found {
            Some(mut w) => {
                out[w] += 1;
                out[v] -= 1;
                while w != v {
                    let s = parent[w] as usize;
                    w = first(s, &flip).0;
                    flip[s] = !flip[s];
                }
            }
            None => target += 1,
        }
    }
    flip
}
