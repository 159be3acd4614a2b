//! Gather loops write only their own particle: a run gives the same bytes
//! for any number of threads.

mod common;
use common::*;

/// The run is large enough for the parallel path.
const PARTICLES: usize = 8000;
const _: () = assert!(PARTICLES > sphgas::parallel::PARALLEL_THRESHOLD);

fn csv_after(threads: usize) -> Vec<u8> {
    let mut s = scene(SOD_2D, Some(PARTICLES));
    s.set_t_end(0.03).unwrap();
    let mut sim = s.build().unwrap();
    sim.set_threads(threads).unwrap();
    sim.advance_to(s.t_end).unwrap();
    let mut out = Vec::new();
    sphgas::io::write_csv(&mut out, &sim.snapshot()).unwrap();
    out
}

#[test]
fn two_dimensional_run_is_bit_identical_for_one_and_two_threads() {
    let one = csv_after(1);
    let two = csv_after(2);
    assert!(one.len() > 100_000);
    assert!(one == two, "CSV output differs between 1 and 2 threads");
}
