use esail_trajectory::indirect::*;
fn days(t: f64) -> f64 { t * time_unit_s() / 86400.0 }
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mk = |ac: f64| Problem { acceleration: ac * 1e-3 / acceleration_unit_m_s2(), departure_radius: 1.0, arrival_radius: 1.524, max_sail_angle_rad: 70f64.to_radians() };
    let s = ShootingSettings { steps: 2000, tolerance: 1e-10, max_iterations: 60 };
    let t0 = std::time::Instant::now();
    let base = mk(args[0]);
    let sol = solve(&base, 2000.0*86400.0/time_unit_s(), &s, 8).unwrap();
    println!("base {} tf {:.4} d {:?}", args[0], days(sol.transfer_time()), t0.elapsed());
    for &a in &args[1..] {
        let p = mk(a);
        match continuation(&p, &sol, base.acceleration, 10, &s) {
            Ok(c) => { let pr = propagate(&p, c.costate(), c.transfer_time(), 2000, |_| std::ops::ControlFlow::Continue(()));
              println!("cont {a}: tf {:.4} d sw {:?}", days(c.transfer_time()), pr.switches.iter().map(|&t| days(t)).collect::<Vec<_>>()) }
            Err(e) => println!("cont {a}: {e}"),
        }
        match solve(&p, 2000.0*86400.0/time_unit_s(), &s, 8) { Ok(c) => println!("direct {a}: tf {:.4}", days(c.transfer_time())), Err(e) => println!("direct {a}: {e}") }
    }
    println!("total {:?}", t0.elapsed());
}
