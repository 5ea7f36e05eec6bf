//! Time the parts of one force evaluation of the default sail (for profiling work; the
//! fastest of 100 batches of 2000 calls each):
//! `cargo run --release -p esail-plant --example profile_parts`.
use esail_plant::forces::ForceBuffers;
use esail_plant::model::Model;
use esail_plant::tidal::TidalFrame;
use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;
use std::time::Instant;

fn main() {
    let cfg = SailConfig::default();
    let plant = Plant::new(&cfg).expect("default sail");
    let model: &Model = plant.model().expect("an NPFEM model");
    let n = plant.n_nodes();
    println!(
        "nodes {n}, factor non-zeros {}",
        model.mass_factor.factor_nonzeros()
    );
    let mut pos = vec![DVec3::ZERO; n];
    plant.positions_rel_hub_m(&mut pos);
    let vel = vec![DVec3::ZERO; n];
    let input = ActuatorInput::safe(&cfg);
    let frame = TidalFrame::new(plant.hub_position_helio_m());
    let mut buffers = ForceBuffers::new(model);
    let mut force = vec![DVec3::ZERO; n];
    let mut work = vec![DVec3::ZERO; n];
    let mut solve_work = model.mass_factor.work();
    // The fastest of many short batches: the best estimate of an idle core when other
    // work shares the machine.
    let (batches, reps) = (100, 2_000);
    let time = |label: &str, f: &mut dyn FnMut()| {
        let fastest = (0..batches)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..reps {
                    f();
                }
                t.elapsed().as_nanos() as f64 / reps as f64
            })
            .fold(f64::INFINITY, f64::min);
        println!("{label:<28} {fastest:8.0} ns");
    };
    time("forces (pic)", &mut || {
        model.forces(&frame, &pos, &vel, 400e3, &input, &mut force, &mut buffers);
    });
    time("forces (no wind)", &mut || {
        model.forces(&frame, &pos, &vel, 0.0, &input, &mut force, &mut buffers);
    });
    time("elastic only", &mut || {
        model.elastic_forces(&pos, &vel, &mut force)
    });
    time("mass solve", &mut || {
        model
            .mass_factor
            .solve_in_place(&mut force, &mut solve_work)
    });
    time("nodal tidal (one by one)", &mut || {
        for (a, &x) in force.iter_mut().zip(&pos) {
            *a += frame.tidal(x).0;
        }
    });
    time("nodal tidal (tidal_into)", &mut || {
        frame.tidal_into(model.simd_path(), &pos, &mut work);
    });
    time("accelerations (pic)", &mut || {
        model.accelerations(&frame, &pos, &vel, 400e3, &input, &mut force, &mut buffers);
    });
    let mut simple_cfg = cfg.clone();
    simple_cfg.propulsion.model = esail_plant::config::ForceModelKind::Simplified;
    let simple = Model::new(&simple_cfg).expect("model");
    time("forces (simplified)", &mut || {
        simple.forces(&frame, &pos, &vel, 400e3, &input, &mut force, &mut buffers);
    });
    time("exp x60", &mut || {
        for k in 0..60 {
            std::hint::black_box(std::hint::black_box(1.0 + k as f64 * 1e-3).exp());
        }
    });
    time("coefficients", &mut || {
        std::hint::black_box(model.force_model.coefficients(std::hint::black_box(1.5e11)));
    });
}
