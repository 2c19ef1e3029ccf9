//! Contact detection: the Verlet list of sphere pairs closer than a skin, built with a uniform
//! cell grid in O(N) (the engine rebuilds it only when some body has moved, or grown, by enough
//! to close the skin), and the carry-over of contact states from one sorted list to the next
//! (used by the sphere–wall pairs).
//!
//! Pairs are kept sorted by `(i, j)` (`i < j`) and sphere–wall pairs by `(sphere, wall)`, so the
//! list, and every sum over it, is the same whatever the thread count. This module owns the
//! search only; the contacts' states are their lists'.

use nalgebra::Vector3;
use rayon::prelude::*;

type V3 = Vector3<f64>;

/// Sphere pairs `(i, j)`, `i < j`, whose gap is below the skin: `|x_j − x_i| < r_i + r_j + skin`.
pub(crate) fn sphere_pairs(
    pos: &[V3],
    radius: &[f64],
    skin: f64,
    parallel: bool,
) -> Vec<(u32, u32)> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let cell = (2.0 * r_max + skin).max(f64::MIN_POSITIVE);
    let mut lo = V3::repeat(f64::INFINITY);
    let mut hi = V3::repeat(f64::NEG_INFINITY);
    for p in pos {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    // cap the grid at ~8 cells per sphere so a very loose cloud does not blow the memory up
    let mut dims = [0usize; 3];
    let mut cell_size = cell;
    loop {
        let mut total = 1usize;
        for a in 0..3 {
            dims[a] = (((hi[a] - lo[a]) / cell_size).floor() as usize + 1).max(1);
            total = total.saturating_mul(dims[a]);
        }
        if total <= 8 * n + 64 {
            break;
        }
        cell_size *= 1.25;
    }
    let cell_of = |p: &V3| -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let k = ((p[a] - lo[a]) / cell_size).floor();
            c[a] = if k < 0.0 {
                0
            } else {
                (k as usize).min(dims[a] - 1)
            };
        }
        c
    };
    let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    // counting sort of the spheres by cell
    let ncells = dims[0] * dims[1] * dims[2];
    let mut start = vec![0u32; ncells + 1];
    let cells: Vec<usize> = pos.iter().map(|p| flat(cell_of(p))).collect();
    for &c in &cells {
        start[c + 1] += 1;
    }
    for k in 0..ncells {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    let neighbours_of = |i: usize, out: &mut Vec<(u32, u32)>, scratch: &mut Vec<u32>| {
        scratch.clear();
        let c = cell_of(&pos[i]);
        let (xi, ri) = (pos[i], radius[i]);
        for dz in -1i64..=1 {
            let z = c[2] as i64 + dz;
            if z < 0 || z >= dims[2] as i64 {
                continue;
            }
            for dy in -1i64..=1 {
                let y = c[1] as i64 + dy;
                if y < 0 || y >= dims[1] as i64 {
                    continue;
                }
                for dx in -1i64..=1 {
                    let x = c[0] as i64 + dx;
                    if x < 0 || x >= dims[0] as i64 {
                        continue;
                    }
                    let k = flat([x as usize, y as usize, z as usize]);
                    for &j in &sorted[start[k] as usize..start[k + 1] as usize] {
                        if (j as usize) <= i {
                            continue;
                        }
                        let reach = ri + radius[j as usize] + skin;
                        if (pos[j as usize] - xi).norm_squared() < reach * reach {
                            scratch.push(j);
                        }
                    }
                }
            }
        }
        scratch.sort_unstable();
        out.extend(scratch.iter().map(|&j| (i as u32, j)));
    };
    if parallel {
        let chunk = 1024;
        let parts: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|b| {
                let mut out = Vec::new();
                let mut scratch = Vec::new();
                for i in b * chunk..((b + 1) * chunk).min(n) {
                    neighbours_of(i, &mut out, &mut scratch);
                }
                out
            })
            .collect();
        parts.concat()
    } else {
        let mut out = Vec::with_capacity(8 * n);
        let mut scratch = Vec::new();
        for i in 0..n {
            neighbours_of(i, &mut out, &mut scratch);
        }
        out
    }
}

/// Carry the state of pairs present in both lists over from `old` to `new` (both sorted by key);
/// new pairs get `T::default()`. O(old + new).
pub(crate) fn carry_over<K: Ord + Copy, T: Copy + Default>(
    old_keys: &[K],
    old_state: &[T],
    new_keys: &[K],
) -> Vec<T> {
    let mut out = Vec::with_capacity(new_keys.len());
    let mut o = 0;
    for k in new_keys {
        while o < old_keys.len() && old_keys[o] < *k {
            o += 1;
        }
        if o < old_keys.len() && old_keys[o] == *k {
            out.push(old_state[o]);
        } else {
            out.push(T::default());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(pos: &[V3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let reach = radius[i] + radius[j] + skin;
                if (pos[j] - pos[i]).norm_squared() < reach * reach {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    #[test]
    fn grid_finds_the_same_pairs_as_brute_force() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 600;
        let pos: Vec<V3> = (0..n)
            .map(|_| V3::new(10.0 * next(), 10.0 * next(), 3.0 * next()))
            .collect();
        let radius: Vec<f64> = (0..n).map(|_| 0.2 + 0.4 * next()).collect();
        let expected = brute(&pos, &radius, 0.1);
        assert_eq!(sphere_pairs(&pos, &radius, 0.1, false), expected);
        assert_eq!(sphere_pairs(&pos, &radius, 0.1, true), expected);
    }

    #[test]
    fn carry_over_keeps_matching_states() {
        let old = [(0u32, 1u32), (0, 3), (2, 5)];
        let st = [1, 2, 3];
        let new = [(0u32, 1u32), (1, 2), (2, 5), (4, 6)];
        assert_eq!(carry_over(&old, &st, &new), vec![1, 0, 3, 0]);
    }
}
