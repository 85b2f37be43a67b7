//! Every vehicle variant's exact derivatives against central finite
//! differences at random points inside the bounds, and the single track's
//! block derivatives against its one-pass reference.

mod common;

use apex_model::{Car, SingleTrack};
use common::*;

const POINTS: usize = 25;

#[test]
fn eval_and_eval_jacobian_agree() {
    let mut rng = Rng::new(1);
    for (name, model) in variants() {
        for _ in 0..POINTS {
            let (z, road) = random_point(model.as_ref(), &mut rng);
            let y = eval(model.as_ref(), &z, &road);
            let (yj, jac) = jacobian(model.as_ref(), &z, &road);
            assert!(y.iter().all(|v| v.is_finite()), "{name}: {y:?}");
            for (a, b) in y.iter().zip(&yj) {
                assert!(
                    (a - b).abs() <= 1e-14 * (1.0 + a.abs()),
                    "{name}: {a} vs {b}"
                );
            }
            let (nz, _) = sizes(model.as_ref());
            let t = model.time_index();
            assert!(jac.chunks(nz).all(|row| row[t] == 0.0), "{name}: t column");
        }
    }
}

/// The one-direction pass equals the Jacobian times the direction, and
/// its outputs the Jacobian pass's.
#[test]
fn directional_derivatives_equal_the_jacobian_times_the_direction() {
    let mut rng = Rng::new(5);
    for (name, model) in variants() {
        let m = model.as_ref();
        let (nz, ny) = sizes(m);
        let sc = scales(m);
        for _ in 0..POINTS {
            let (z, road) = random_point(m, &mut rng);
            let (yj, jac) = jacobian(m, &z, &road);
            let dz: Vec<f64> = sc.iter().map(|s| s * rng.range(-1.0, 1.0)).collect();
            let (mut y, mut dy) = (vec![0.0; ny], vec![0.0; ny]);
            m.eval_directional(&z, &road, &dz, &mut y, &mut dy);
            for r in 0..ny {
                let row = &jac[r * nz..(r + 1) * nz];
                let want: f64 = row.iter().zip(&dz).map(|(a, b)| a * b).sum();
                let size: f64 = row.iter().zip(&dz).map(|(a, b)| (a * b).abs()).sum();
                assert!(
                    (dy[r] - want).abs() <= 1e-13 * size.max(1e-300),
                    "{name}: row {r}: {} vs {want}",
                    dy[r]
                );
                assert!(
                    (y[r] - yj[r]).abs() <= 1e-14 * (1.0 + yj[r].abs()),
                    "{name}: y {} vs {}",
                    y[r],
                    yj[r]
                );
            }
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = Rng::new(2);
    for (name, model) in variants() {
        let m = model.as_ref();
        let (nz, _) = sizes(m);
        let sc = scales(m);
        let mut worst = 0.0f64;
        for _ in 0..POINTS {
            let (z, road) = random_point(m, &mut rng);
            let (_, jac) = jacobian(m, &z, &road);
            let fd = fd_jacobian(|z| eval(m, z, &road), &z, &sc, 1e-6);
            let (e, i, j) = scaled_row_error(&jac, &fd, nz, &sc);
            assert!(
                e < 1e-6,
                "{name}: row {i} col {j}: {} vs {} (err {e:e})",
                jac[i * nz + j],
                fd[i * nz + j]
            );
            worst = worst.max(e);
        }
        eprintln!("{name}: worst scaled Jacobian error vs FD {worst:.1e}");
    }
}

#[test]
fn hessians_match_finite_differences_of_the_jacobian() {
    let mut rng = Rng::new(3);
    for (name, model) in variants() {
        let m = model.as_ref();
        let (nz, ny) = sizes(m);
        let sc = scales(m);
        let mut worst = 0.0f64;
        for _ in 0..POINTS {
            let (z, road) = random_point(m, &mut rng);
            let w: Vec<f64> = (0..ny).map(|_| rng.range(-1.0, 1.0)).collect();
            let h = hessian(m, &z, &road, &w);
            // symmetric, t row and column zero
            for i in 0..nz {
                for j in 0..nz {
                    assert_eq!(h[i * nz + j], h[j * nz + i], "{name}: symmetry {i} {j}");
                }
                assert_eq!(h[i * nz + m.time_index()], 0.0);
            }
            // gradient of sum w_i y_i from the Jacobian, differentiated numerically
            let grad = |z: &[f64]| {
                let (_, jac) = jacobian(m, z, &road);
                (0..nz)
                    .map(|j| (0..ny).map(|i| w[i] * jac[i * nz + j]).sum())
                    .collect::<Vec<f64>>()
            };
            let fd = fd_jacobian(grad, &z, &sc, 1e-6);
            // measured against the largest scaled entry of the whole Hessian
            let hmax = (0..nz * nz)
                .map(|k| (h[k] * sc[k / nz] * sc[k % nz]).abs())
                .fold(0.0, f64::max);
            for k in 0..nz * nz {
                let e = ((h[k] - fd[k]) * sc[k / nz] * sc[k % nz]).abs() / hmax;
                assert!(
                    e < 1e-6,
                    "{name}: H[{}][{}] = {} vs FD {} (err {e:e})",
                    k / nz,
                    k % nz,
                    h[k],
                    fd[k]
                );
                worst = worst.max(e);
            }
        }
        eprintln!("{name}: worst scaled Hessian error vs FD {worst:.1e}");
    }
}

fn single_tracks() -> Vec<(&'static str, SingleTrack)> {
    let car = Car::default();
    [
        "st-ce-battery",
        "st-ce-nobattery",
        "st-dq-battery",
        "st-dq-nobattery",
    ]
    .into_iter()
    .map(|n| {
        let c = apex_model::registry::resolve(n, &car).unwrap().1;
        (n, SingleTrack::new(&c).unwrap())
    })
    .collect()
}

/// The block assembly equals the one-pass reference to rounding.
#[test]
fn block_derivatives_equal_the_one_pass_reference() {
    let mut rng = Rng::new(4);
    for (name, st) in single_tracks() {
        let (nz, ny) = sizes(&st);
        for _ in 0..POINTS {
            let (z, road) = random_point(&st, &mut rng);
            let (y, jac) = jacobian(&st, &z, &road);
            let mut y_ref = vec![0.0; ny];
            let mut jac_ref = vec![0.0; ny * nz];
            st.eval_jacobian_reference(&z, &road, &mut y_ref, &mut jac_ref);
            for (a, b) in y.iter().zip(&y_ref) {
                assert!(
                    (a - b).abs() <= 1e-15 * (1.0 + b.abs()),
                    "{name}: y {a} vs {b}"
                );
            }
            let sc = scales(&st);
            let (e, i, j) = scaled_row_error(&jac, &jac_ref, nz, &sc);
            assert!(e < 1e-12, "{name}: jac[{i}][{j}] {e:e}");

            let w: Vec<f64> = (0..ny).map(|_| rng.range(-1.0, 1.0)).collect();
            let h = hessian(&st, &z, &road, &w);
            let mut h_ref = vec![0.0; nz * nz];
            st.eval_hessian_reference(&z, &road, &w, &mut h_ref);
            let hmax = (0..nz * nz)
                .map(|k| (h_ref[k] * sc[k / nz] * sc[k % nz]).abs())
                .fold(0.0, f64::max);
            for k in 0..nz * nz {
                let e = ((h[k] - h_ref[k]) * sc[k / nz] * sc[k % nz]).abs() / hmax;
                assert!(
                    e < 1e-11,
                    "{name}: H[{}][{}] {} vs {} ({e:e})",
                    k / nz,
                    k % nz,
                    h[k],
                    h_ref[k]
                );
            }
        }
    }
}

/// Weights that pick one output give that output's own Hessian: checks
/// that no output is dropped from the weighted sum.
#[test]
fn unit_weights_pick_single_outputs() {
    let mut rng = Rng::new(5);
    for (name, st) in single_tracks() {
        let (nz, ny) = sizes(&st);
        let sc = scales(&st);
        let (z, road) = random_point(&st, &mut rng);
        for r in 0..ny {
            let mut w = vec![0.0; ny];
            w[r] = 1.0;
            let h = hessian(&st, &z, &road, &w);
            let mut h_ref = vec![0.0; nz * nz];
            st.eval_hessian_reference(&z, &road, &w, &mut h_ref);
            let hmax = (0..nz * nz)
                .map(|k| (h_ref[k] * sc[k / nz] * sc[k % nz]).abs())
                .fold(1e-300, f64::max);
            for k in 0..nz * nz {
                let e = ((h[k] - h_ref[k]) * sc[k / nz] * sc[k % nz]).abs() / hmax;
                assert!(
                    e < 1e-11,
                    "{name}: output {r}: H[{}][{}] ({e:e})",
                    k / nz,
                    k % nz
                );
            }
        }
    }
}
