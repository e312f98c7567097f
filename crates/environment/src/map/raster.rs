//! Raster primitives shared by the map and its masks: cell traversal along a segment and the
//! exact Euclidean distance transform.

use std::ops::ControlFlow;

/// `v.floor() as i64` without the library call (x86-64's baseline has no rounding
/// instruction, so `floor` is a function call there): the same value for every `f64`, NaN
/// (0) and saturation included.
#[inline]
fn floor_i64(v: f64) -> i64 {
    let i = v as i64;
    if (i as f64) > v {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// Visits, in order, every cell of a `nx` × `ny` grid of square cells of size `cell` that the
/// segment `a → b` passes through (Amanatides–Woo traversal), with the parameter interval
/// `[t0, t1] ⊂ [0, 1]` of the segment inside that cell.
///
/// Cells outside the grid are reported with `None`; the walk stops as soon as the callback
/// returns `ControlFlow::Break`. Returns `true` if the walk reached `b`.
pub fn walk_segment(
    nx: usize,
    ny: usize,
    cell: f64,
    a: (f64, f64),
    b: (f64, f64),
    mut visit: impl FnMut(Option<(usize, usize)>, f64, f64) -> ControlFlow<()>,
) -> bool {
    let (ax, ay) = (a.0 / cell, a.1 / cell);
    let (bx, by) = (b.0 / cell, b.1 / cell);
    let (dx, dy) = (bx - ax, by - ay);
    let mut ix = floor_i64(ax);
    let mut iy = floor_i64(ay);
    let end_x = floor_i64(bx);
    let end_y = floor_i64(by);
    let step_x: i64 = if dx > 0.0 { 1 } else { -1 };
    let step_y: i64 = if dy > 0.0 { 1 } else { -1 };
    // Parameter distance between vertical / horizontal cell boundaries.
    let t_delta_x = if dx != 0.0 {
        (1.0 / dx).abs()
    } else {
        f64::INFINITY
    };
    let t_delta_y = if dy != 0.0 {
        (1.0 / dy).abs()
    } else {
        f64::INFINITY
    };
    let mut t_max_x = if dx > 0.0 {
        ((ix as f64 + 1.0) - ax) / dx
    } else if dx < 0.0 {
        (ix as f64 - ax) / dx
    } else {
        f64::INFINITY
    };
    let mut t_max_y = if dy > 0.0 {
        ((iy as f64 + 1.0) - ay) / dy
    } else if dy < 0.0 {
        (iy as f64 - ay) / dy
    } else {
        f64::INFINITY
    };
    let mut t = 0.0;
    // A segment crosses at most |Δix| + |Δiy| + 1 cells; the bound guards against rounding.
    let max_steps = (end_x - ix).unsigned_abs() + (end_y - iy).unsigned_abs() + 2;
    for _ in 0..max_steps {
        let cell_id = if ix >= 0 && iy >= 0 && (ix as usize) < nx && (iy as usize) < ny {
            Some((ix as usize, iy as usize))
        } else {
            None
        };
        let last = ix == end_x && iy == end_y;
        let t_next = if last {
            1.0
        } else {
            t_max_x.min(t_max_y).min(1.0)
        };
        if visit(cell_id, t, t_next).is_break() {
            return false;
        }
        if last || t_next >= 1.0 {
            return true;
        }
        t = t_next;
        if t_max_x < t_max_y {
            ix += step_x;
            t_max_x += t_delta_x;
        } else {
            iy += step_y;
            t_max_y += t_delta_y;
        }
    }
    true
}

/// Squared Euclidean distance, in cells, from every cell centre to the nearest cell for which
/// `is_source` holds (exact, Felzenszwalb–Huttenlocher). Cells with no source anywhere get
/// `f64::INFINITY`.
///
/// The sources are binary, so the first (column) pass is the distance to the nearest source in
/// the same column, computed by two sweeps over whole rows (contiguous memory); the second pass
/// is the lower envelope of parabolas along each row, rows in parallel.
pub fn squared_distance_transform(
    nx: usize,
    ny: usize,
    is_source: impl Fn(usize) -> bool,
) -> Vec<f64> {
    let big = 1e20;
    // Column distances, in cells (`u32::MAX` for no source above), swept down then up.
    let none = u32::MAX;
    let mut g = vec![none; nx * ny];
    for iy in 0..ny {
        let (done, rest) = g.split_at_mut(iy * nx);
        let row = &mut rest[..nx];
        let above = iy.checked_sub(1).map(|p| &done[p * nx..(p + 1) * nx]);
        for ix in 0..nx {
            row[ix] = if is_source(iy * nx + ix) {
                0
            } else {
                match above {
                    Some(a) if a[ix] != none => a[ix] + 1,
                    _ => none,
                }
            };
        }
    }
    for iy in (0..ny.saturating_sub(1)).rev() {
        let (head, tail) = g.split_at_mut((iy + 1) * nx);
        let (row, below) = (&mut head[iy * nx..], &tail[..nx]);
        for (r, b) in row.iter_mut().zip(below) {
            if *b != none && *b + 1 < *r {
                *r = *b + 1;
            }
        }
    }
    let mut grid = vec![0.0; nx * ny];
    let row = |iy: usize, out: &mut [f64]| {
        let f: Vec<f64> = g[iy * nx..(iy + 1) * nx]
            .iter()
            .map(|&d| {
                if d == none {
                    big
                } else {
                    f64::from(d) * f64::from(d)
                }
            })
            .collect();
        let (mut v, mut z) = (vec![0usize; nx], vec![0.0; nx + 1]);
        dt_1d(&f, out, &mut v, &mut z);
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        grid.par_chunks_mut(nx)
            .enumerate()
            .for_each(|(iy, out)| row(iy, out));
    }
    #[cfg(not(feature = "parallel"))]
    for (iy, out) in grid.chunks_mut(nx).enumerate() {
        row(iy, out);
    }
    for g in &mut grid {
        if *g >= big * 0.5 {
            *g = f64::INFINITY;
        }
    }
    grid
}

/// One-dimensional squared distance transform of the sampled function `f` (lower envelope of
/// parabolas).
fn dt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let qf = q as f64;
        loop {
            let p = v[k];
            let pf = p as f64;
            let s = ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * qf - 2.0 * pf);
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            if s <= z[k] {
                // k == 0: replace the only parabola.
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (q, dq) in d.iter_mut().enumerate().take(n) {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let p = v[k] as f64;
        *dq = (qf - p) * (qf - p) + f[v[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_i64_is_floor() {
        let mut vals = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            -1.0 - 1e-12,
            2.999_999_999_999,
            -7.25,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            9.2e18,
            -9.3e18,
        ];
        vals.extend((0..2000).map(|k| (k as f64 - 1000.0) * 0.37 + 1e-9 * k as f64));
        for v in vals {
            assert_eq!(floor_i64(v), v.floor() as i64, "{v}");
        }
    }

    #[test]
    fn walk_visits_contiguous_cells_and_covers_the_segment() {
        let mut cells = Vec::new();
        let mut last_t = 0.0;
        let done = walk_segment(10, 10, 1.0, (0.5, 0.5), (7.2, 3.9), |c, t0, t1| {
            assert!((t0 - last_t).abs() < 1e-12);
            assert!(t1 >= t0);
            last_t = t1;
            cells.push(c.unwrap());
            ControlFlow::Continue(())
        });
        assert!(done);
        assert!((last_t - 1.0).abs() < 1e-12);
        assert_eq!(cells.first(), Some(&(0, 0)));
        assert_eq!(cells.last(), Some(&(7, 3)));
        for w in cells.windows(2) {
            let dx = w[0].0.abs_diff(w[1].0);
            let dy = w[0].1.abs_diff(w[1].1);
            assert_eq!(dx + dy, 1, "4-connected steps");
        }
        assert_eq!(cells.len(), 7 + 3 + 1);
    }

    #[test]
    fn walk_reports_outside_cells_and_negative_directions() {
        let mut outside = 0;
        walk_segment(4, 4, 10.0, (35.0, 35.0), (-5.0, 15.0), |c, _, _| {
            if c.is_none() {
                outside += 1;
            }
            ControlFlow::Continue(())
        });
        assert!(outside >= 1);
        let mut n = 0;
        walk_segment(4, 4, 10.0, (5.0, 5.0), (5.0, 5.0), |c, t0, t1| {
            assert_eq!(c, Some((0, 0)));
            assert_eq!((t0, t1), (0.0, 1.0));
            n += 1;
            ControlFlow::Continue(())
        });
        assert_eq!(n, 1);
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let (nx, ny) = (23, 17);
        let src = |i: usize| i % 37 == 3 || i == 200 || (i % 23 == 20 && i / 23 > 9);
        let d = squared_distance_transform(nx, ny, src);
        for iy in 0..ny {
            for ix in 0..nx {
                let mut best = f64::INFINITY;
                for j in 0..nx * ny {
                    if src(j) {
                        let (jx, jy) = ((j % nx) as f64, (j / nx) as f64);
                        best = best.min((jx - ix as f64).powi(2) + (jy - iy as f64).powi(2));
                    }
                }
                assert!((d[iy * nx + ix] - best).abs() < 1e-9);
            }
        }
        let none = squared_distance_transform(3, 3, |_| false);
        assert!(none.iter().all(|v| v.is_infinite()));
    }
}
