// temporary diagnostic (not to be committed)
use sphgas::scene::Scene;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let mut sc = Scene::from_file(std::path::Path::new(&path)).unwrap();
    sc.set_t_end(2.2).unwrap();
    let mut sim = sc.build_sim::<1>().unwrap();
    sim.set_threads(1).unwrap();
    sim.prepare().unwrap();
    let watch = [498u64, 499, 500, 501, 502];
    let mut hist: std::collections::VecDeque<String> = Default::default();
    let mut prev_e = vec![0.0; 1000];
    loop {
        let p = sim.particles();
        for (k, &id) in p.id.iter().enumerate() {
            prev_e[id as usize] = p.internal_energy[k];
        }
        match sim.step_until(2.2) {
            Ok(info) => {
                let p = sim.particles();
                let mut s = format!(
                    "t={:.6} dt={:.3e} lim={:?} dt1={:.3e} dt2={:.3e} n={} rm={}\n",
                    info.time,
                    info.dt,
                    info.limiter,
                    info.dt_force,
                    info.dt_courant,
                    info.particle_count,
                    info.removed
                );
                for (k, &id) in p.id.iter().enumerate() {
                    if watch.contains(&id) {
                        let e = p.internal_energy[k];
                        s += &format!("   id={} x={:.5} v={:.4} rho={:.4e} h={:.4e} e={:.4e} dedt~{:.3e} rel={:.3}\n", id, p.position[k][0], p.velocity[k][0], p.density[k], p.smoothing_length[k], e, (e - prev_e[id as usize]) / info.dt, (e - prev_e[id as usize]) / prev_e[id as usize]);
                    }
                }
                hist.push_back(s);
                if hist.len() > 12 {
                    hist.pop_front();
                }
                if info.step % 2000 == 0 {
                    eprint!("{}", hist.back().unwrap());
                }
                if sim.time() >= 2.2 {
                    println!("done steps {}", sim.steps());
                    break;
                }
            }
            Err(e) => {
                for s in &hist {
                    print!("{s}");
                }
                println!("ERR {e}");
                // neighbour state
                let p = sim.particles();
                let mut v: Vec<(f64, u64, f64, f64, f64)> =
                    p.id.iter()
                        .enumerate()
                        .map(|(k, &id)| {
                            (
                                p.position[k][0],
                                id,
                                p.density[k],
                                p.smoothing_length[k],
                                p.internal_energy[k],
                            )
                        })
                        .collect();
                v.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
                for w in &v {
                    if (490..=510).contains(&w.1) {
                        println!(
                            "  x={:.5} id={} rho={:.4e} h={:.4e} e={:.4e}",
                            w.0, w.1, w.2, w.3, w.4
                        );
                    }
                }
                println!("extent {} {} n {}", v[0].0, v.last().unwrap().0, v.len());
                break;
            }
        }
    }
}
