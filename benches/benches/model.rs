//! Cost of one model evaluation at a collocation point, per vehicle
//! variant: values (`eval`), values + Jacobian (`eval_jacobian`) and the
//! weighted Hessian (`eval_hessian`). The transcription calls these for
//! every collocation point every solver iteration. For the single track
//! the one-pass reference derivatives are measured too (`*_reference`);
//! for the point mass the hand-written Hessian (`eval_hessian_by_hand`).
//!
//! Run: `cargo bench -p apex-benches --bench model`.

use std::hint::black_box;

use apex_model::{Car, Kinematics, PointMass, RoadPoint, SingleTrack, VehicleModel};
use criterion::{Criterion, criterion_group, criterion_main};

/// A typical point: a 30 m/s turn of radius 100 m, mildly accelerating,
/// with nonzero controls and (battery on) some battery power.
fn typical_point(model: &dyn VehicleModel) -> (Vec<f64>, RoadPoint) {
    let road = RoadPoint {
        kappa: 0.01,
        w_left: 6.0,
        w_right: 6.0,
    };
    let k = Kinematics {
        t: 42.0,
        u: 30.0,
        yaw_rate: 0.3,
        n: 1.0,
        alpha: 0.02,
        ax: 0.5,
        ay: 9.0,
        ..Default::default()
    };
    let nz = model.states().len() + model.controls().len();
    let mut z = vec![0.0; nz];
    model.guess(&k, &road, &mut z);
    for (i, v) in model.states().iter().chain(model.controls()).enumerate() {
        match v.name {
            "P_b_W" => z[i] = 8e3,
            "P_h_W" => z[i] = -200.0,
            "omega_delta_radps" => z[i] = 0.05,
            "j_g_mps3" | "j_b_mps3" | "j_h_mps3" => z[i] = 1.5,
            _ => {}
        }
    }
    (z, road)
}

fn bench_model(c: &mut Criterion, name: &str, model: &dyn VehicleModel, st: Option<&SingleTrack>) {
    let (z, road) = typical_point(model);
    let nz = z.len();
    let ny = model.states().len() + model.path_constraints().len() + 1;
    let mut y = vec![0.0; ny];
    let mut jac = vec![0.0; ny * nz];
    let mut hess = vec![0.0; nz * nz];
    let w: Vec<f64> = (0..ny).map(|i| 0.1 + 0.01 * i as f64).collect();
    let mut g = c.benchmark_group(name);
    g.bench_function("eval", |b| {
        b.iter(|| model.eval(black_box(&z), black_box(&road), &mut y))
    });
    g.bench_function("eval_jacobian", |b| {
        b.iter(|| model.eval_jacobian(black_box(&z), black_box(&road), &mut y, &mut jac))
    });
    g.bench_function("eval_hessian", |b| {
        b.iter(|| model.eval_hessian(black_box(&z), black_box(&road), black_box(&w), &mut hess))
    });
    if let Some(st) = st {
        g.bench_function("eval_jacobian_reference", |b| {
            b.iter(|| st.eval_jacobian_reference(black_box(&z), black_box(&road), &mut y, &mut jac))
        });
        g.bench_function("eval_hessian_reference", |b| {
            b.iter(|| {
                st.eval_hessian_reference(black_box(&z), black_box(&road), black_box(&w), &mut hess)
            })
        });
    }
    g.finish();
}

fn models(c: &mut Criterion) {
    let car = Car::default();
    let pm = apex_model::registry::build("pm", &car).unwrap();
    bench_model(c, "pm", pm.as_ref(), None);
    let pm = PointMass::new(&car).unwrap();
    let (z, road) = typical_point(&pm);
    let w: Vec<f64> = (0..7).map(|i| 0.1 + 0.01 * i as f64).collect();
    let mut hess = vec![0.0; z.len() * z.len()];
    c.bench_function("pm/eval_hessian_by_hand", |b| {
        b.iter(|| {
            pm.eval_hessian_by_hand(black_box(&z), black_box(&road), black_box(&w), &mut hess)
        })
    });
    for name in [
        "st-ce-battery",
        "st-ce-nobattery",
        "st-dq-battery",
        "st-dq-nobattery",
    ] {
        let st = SingleTrack::new(&apex_model::registry::resolve(name, &car).unwrap().1).unwrap();
        bench_model(c, name, &st, Some(&st));
    }
    // the lap bench's Magic Formula car (the linear tyre's cornering stiffness)
    let mut mf = apex_model::registry::resolve("st-dq-battery", &car)
        .unwrap()
        .1;
    let tyre = apex_model::components::MagicFormulaTyre {
        stiffness_factor: 14.65,
        shape_factor: 1.3,
        curvature_factor: 0.0,
        friction_coefficient: 1.05,
    };
    mf.tyres.front = Box::new(tyre.clone());
    mf.tyres.rear = Box::new(tyre);
    let st = SingleTrack::new(&mf).unwrap();
    bench_model(c, "st-dq-battery-mf", &st, Some(&st));
}

/// The single-track Hessian's blocks on their own (where the time goes):
/// chassis in `HyperDual<5>`, powertrain and battery in `<2>`,
/// kinematics in `<4>`; and the chassis in `f64` and in num-dual's
/// `Dual2SVec64<5>` (the number type of the Hessian blocks before
/// `apex_model::hyperdual`, the same derivatives bit for bit) for
/// comparison.
fn blocks(c: &mut Criterion) {
    use apex_model::ad::seed2;
    use apex_model::kinematics::time_per_metre;
    let st = SingleTrack::new(&Car::default()).unwrap();
    let p = st.physics();
    let mut g = c.benchmark_group("st-dq-battery blocks");
    g.bench_function("chassis_dual2_5", |b| {
        b.iter(|| {
            let [u, v, om, de, pw] = seed2(black_box([30.0, 0.2, 0.3, 0.03, 40e3]));
            black_box(p.chassis(u, v, om, de, pw))
        })
    });
    g.bench_function("chassis_num_dual2_5", |b| {
        b.iter(|| {
            let x = black_box([30.0, 0.2, 0.3, 0.03, 40e3]);
            let [u, v, om, de, pw]: [num_dual::Dual2SVec64<5>; 5] =
                std::array::from_fn(|i| num_dual::Dual2SVec64::from_re(x[i]).derivative(i));
            black_box(p.chassis(u, v, om, de, pw))
        })
    });
    g.bench_function("chassis_f64", |b| {
        b.iter(|| black_box(p.chassis(black_box(30.0), 0.2, 0.3, 0.03, 40e3)))
    });
    g.bench_function("powertrain_dual2_2", |b| {
        b.iter(|| {
            let [x, u] = seed2(black_box([40e3, 30.0]));
            black_box(p.pt.traction(x, u))
        })
    });
    g.bench_function("battery_dual2_2", |b| {
        b.iter(|| {
            let [q, pb] = seed2(black_box([18000.0, 8e3]));
            black_box(p.battery_current(q, pb))
        })
    });
    g.bench_function("kinematics_dual2_4", |b| {
        b.iter(|| {
            let [u, v, n, al] = seed2(black_box([30.0, 0.2, 1.0, 0.03]));
            black_box(time_per_metre(u, v, n, al, 0.01))
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // no plots: the plotting backend finds no font on this machine
    config = Criterion::default().without_plots();
    targets = models, blocks
}
criterion_main!(benches);
