//! Everything that follows from positions, density and energy, in order:
//! the state checked, the cell list and pair lists, density and h (the
//! scheme's density pass, repeated with wider lists while h outgrows them),
//! pressure and sound speed (eq. 10), the boundaries after density. Also the
//! reordering of rows by cell for cache locality.

use super::{Sim, Stage};
use crate::boundary::Boundaries;
use crate::eos::IdealGas;
use crate::hydro::Neighbourhood;
use crate::math::Vector;
use crate::parallel::Exec;
use crate::particles::Particles;
use crate::search::CellList;
use crate::{Error, Result};
use std::time::Instant;

/// At most this many density passes per evaluation: a particle alone at a
/// free edge has no consistent h and grows by the scheme's factor per round;
/// after a few rounds it keeps what it has.
const MAX_ROUNDS: u32 = 4;

impl<const D: usize> Sim<D> {
    /// Derive the state from positions, density and energy. Refuses a
    /// non-finite or non-positive density or energy.
    pub(super) fn derive(&mut self) -> Result<()> {
        let sums = self.scheme.sums_density();
        self.check_state(self.exec(), !sums)?;
        let exec = Exec::new(&self.pool, self.particles.len());
        self.scheme.before_search(exec, &mut self.particles);
        let reach = self.scheme.search_reach();
        let mut rounds = 0;
        loop {
            self.rebuild_lists(reach)?;
            if !sums {
                break;
            }
            let n = Neighbourhood {
                exec: Exec::new(&self.pool, self.particles.len()),
                pairs: &self.pairs,
                geometry: &self.geometry,
            };
            let clock = Instant::now();
            let pass = self.scheme.density(&n, &mut self.particles);
            self.timings.add(Stage::Density, clock);
            self.timings.density_passes += 1;
            self.timings.newton_iterations += pass.iterations;
            self.timings.density_particles += pass.particles;
            rounds += 1;
            // Another round re-solves every h: on all parts or none.
            let wider = self.any_part(pass.needs_wider_lists)?;
            if !wider || rounds >= MAX_ROUNDS {
                break;
            }
            // A part's copies were cut for the h of its last exchange: h
            // that needs wider lists needs wider bands of copies too (the
            // owned rows stay, their h as solved; copies come afresh).
            self.exchange()?;
        }
        self.after_density_pass()?;
        let exec = Exec::new(&self.pool, self.particles.len());
        if sums {
            self.check_state(exec, true)?;
        }
        let clock = Instant::now();
        self.gas_pressure();
        self.timings.add(Stage::Density, clock);
        let (exec, eos) = (Exec::new(&self.pool, self.particles.len()), self.eos);
        let clock = Instant::now();
        let changed = self.boundaries.after_density(
            &mut self.particles,
            self.gas,
            &self.pairs,
            &self.geometry,
            self.scheme.kernel(),
        );
        if changed {
            equation_of_state(exec, &eos, &mut self.particles, self.gas);
        }
        self.timings.add(Stage::Boundaries, clock);
        Ok(())
    }

    /// After the leapfrog's closing kick (positions unchanged): the state
    /// checked, h from ρ where the scheme integrates ρ with adaptive h, and
    /// the equation of state (eq. 10) for the kicked energy and density.
    pub(super) fn after_kick(&mut self) -> Result<()> {
        let sums = self.scheme.sums_density();
        self.check_state(self.exec(), !sums)?;
        let exec = Exec::new(&self.pool, self.particles.len());
        self.scheme.before_search(exec, &mut self.particles);
        let clock = Instant::now();
        // The positions and lists are the last force pass's.
        self.gas_pressure();
        self.timings.add(Stage::Density, clock);
        Ok(())
    }

    /// The equation of state (eq. 10) for the gas rows, then the scheme's
    /// own pressure where it has one
    /// ([`crate::hydro::Scheme::after_equation_of_state`]).
    fn gas_pressure(&mut self) {
        let exec = Exec::new(&self.pool, self.particles.len());
        equation_of_state(exec, &self.eos, &mut self.particles, 0);
        let n = Neighbourhood {
            exec,
            pairs: &self.pairs,
            geometry: &self.geometry,
        };
        self.scheme.after_equation_of_state(&n, &mut self.particles);
    }

    /// Rebuild the cell list and the pair lists with the reach of the last ones.
    pub(super) fn rebuild_cells(&mut self) -> Result<()> {
        let reach = self.pairs.reach();
        self.rebuild_lists(reach)
    }

    /// The cell list and, from it, the pair lists within `reach`·max(h_i, h_j).
    /// The per-row buffers grow first if there are more rows than they have
    /// room for, and after the build if the lists widened (an error if the
    /// memory is not there).
    pub(super) fn rebuild_lists(&mut self, reach: f64) -> Result<()> {
        self.reserve_if_grown()?;
        let clock = Instant::now();
        rebuild(
            &mut self.cells,
            &self.particles,
            &self.boundaries.domain.lo,
            &self.boundaries.domain.hi,
            &self.boundaries.kinds,
            reach,
            &mut self.cell_scratch,
        )?;
        self.timings.add(Stage::Cells, clock);
        let clock = Instant::now();
        let exec = Exec::new(&self.pool, self.particles.len());
        self.scheme
            .build_pairs(exec, &self.cells, &self.particles, &mut self.pairs, reach)?;
        self.timings.add(Stage::Pairs, clock);
        // The scheme's buffers by pair-list slot, for a wider stride.
        self.reserve_if_grown()?;
        self.list_h.clone_from(&self.particles.smoothing_length);
        self.timings.pair_builds += 1;
        self.timings.pair_entries += self.pairs.total() as u64;
        Ok(())
    }

    /// Reorder the particle arrays by cell so that neighbours are close in
    /// memory (gas rows first, then boundary rows, each by cell), then rebuild
    /// the cell list for the new order.
    pub(super) fn reorder(&mut self) -> Result<()> {
        self.sort_rows_by_cell();
        self.rebuild_cells()
    }

    /// The row order of [`Sim::reorder`] from the last cell list, in
    /// `self.order`, applied to the particles (the caller rebuilds the
    /// lists, and reorders whatever else it keeps by row the same way).
    pub(super) fn sort_rows_by_cell(&mut self) {
        let mut order = std::mem::take(&mut self.order);
        order.clear();
        let kind = &self.particles.kind;
        let by_cell = self.cells.order();
        match self.owned() {
            None => order.extend(by_cell.iter().filter(|&&i| kind[i as usize].is_gas())),
            // A part's own gas first, then the copies ([`Sim::gas_count`]).
            Some(owned) => {
                for own in [true, false] {
                    order.extend(by_cell.iter().filter(|&&i| {
                        kind[i as usize].is_gas() && (owned[i as usize] != 0.0) == own
                    }));
                }
            }
        }
        order.extend(by_cell.iter().filter(|&&i| !kind[i as usize].is_gas()));
        self.particles.permute(&order, &mut self.permute);
        self.order = order;
    }

    /// The first particle (lowest row) with a non-finite or non-positive
    /// density (when `check_density`) or energy, or a non-finite position.
    fn check_state(&self, exec: Exec, check_density: bool) -> Result<()> {
        match first_bad_row(exec, &self.particles, check_density) {
            None => Ok(()),
            Some((i, quantity, value)) => Err(Error::Unstable {
                time: self.time,
                particle: Some(self.particles.id[i]),
                quantity,
                value,
            }),
        }
    }
}

/// The lowest row with a non-finite or non-positive density (when
/// `check_density`) or internal energy, or a non-finite position: the row,
/// the quantity and its value.
fn first_bad_row<const D: usize>(
    exec: Exec,
    p: &Particles<D>,
    check_density: bool,
) -> Option<(usize, &'static str, f64)> {
    let bad = |v: f64| !(v.is_finite() && v > 0.0);
    let bad_density = |v: f64| check_density && bad(v);
    let found = exec.map_reduce(
        p.len(),
        usize::MAX,
        |i| {
            if bad_density(p.density[i])
                || bad(p.internal_energy[i])
                || !p.position[i].iter().all(|v| v.is_finite())
            {
                i
            } else {
                usize::MAX
            }
        },
        usize::min,
    );
    if found >= p.len() {
        return None;
    }
    let i = found;
    let (quantity, value) = if bad_density(p.density[i]) {
        ("density", p.density[i])
    } else if bad(p.internal_energy[i]) {
        ("internal_energy", p.internal_energy[i])
    } else {
        (
            "position",
            p.position[i]
                .iter()
                .copied()
                .find(|v| !v.is_finite())
                .unwrap_or(f64::NAN),
        )
    };
    Some((i, quantity, value))
}

/// Pressure and sound speed from density and energy (eq. 10), for rows `first..`.
fn equation_of_state<const D: usize>(
    exec: Exec,
    eos: &IdealGas,
    p: &mut Particles<D>,
    first: usize,
) {
    let (density, energy) = (&p.density[first..], &p.internal_energy[first..]);
    exec.for_each2(
        &mut p.pressure[first..],
        &mut p.sound_speed[first..],
        |i, pr, c| {
            *pr = eos.pressure(density[i], energy[i]);
            *c = eos.sound_speed(density[i], *pr);
        },
    );
}

/// Rebuild the cell list (a free function so that callers can keep other
/// fields of the simulation borrowed) for searches of radius `reach`·h: the
/// cells are a fraction (see [`cell_split`]) of the search radius of a
/// typical particle (see [`CELL_QUANTILE`]), not of the largest, so that
/// where h varies the small searches, most of them, scan few cells; the
/// large ones scan more, smaller cells. `scratch` is reused. The edge is at
/// most that of cells sized by the largest radius, so on a wrapping axis it
/// stays within half the period whenever that did.
fn rebuild<const D: usize>(
    cells: &mut CellList<D>,
    particles: &Particles<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    boundaries: &Boundaries<D>,
    reach: f64,
    scratch: &mut Vec<f64>,
) -> Result<()> {
    scratch.clear();
    scratch.extend_from_slice(&particles.smoothing_length);
    let typical = if scratch.is_empty() {
        0.0
    } else {
        let k = ((scratch.len() - 1) as f64 * CELL_QUANTILE) as usize;
        *scratch.select_nth_unstable_by(k, f64::total_cmp).1
    };
    cells
        .rebuild(
            &particles.position,
            lo,
            hi,
            boundaries.wrapping(),
            reach * typical / cell_split(D),
        )
        .map_err(|e| Error::NotReady(e.to_string()))
}

/// The quantile of h over the particles that sizes the cells.
const CELL_QUANTILE: f64 = 0.5;

/// Cells per search radius: a query visits 2·split + 1 cells per axis. Cells
/// of half the radius waste fewer candidates in 2D and 3D (measured: 30 %
/// fewer per query in 2D); in 1D the per-cell overhead wins.
fn cell_split(dim: usize) -> f64 {
    match dim {
        1 => 1.0,
        _ => 2.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{Kind, NewParticle};

    fn particles(values: &[(f64, f64, f64)]) -> Particles<1> {
        let mut p = Particles::<1>::default();
        for (k, &(x, density, internal_energy)) in values.iter().enumerate() {
            p.push(
                k as u64,
                NewParticle {
                    kind: Kind::Gas,
                    position: Vector::<1>::new(x),
                    velocity: Vector::<1>::zeros(),
                    mass: 1.0,
                    density,
                    internal_energy,
                    smoothing_length: 0.1,
                },
            );
        }
        p
    }

    #[test]
    fn the_lowest_bad_row_is_named_with_its_quantity() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let exec = Exec::new(&pool, 4);
        let p = particles(&[
            (0.0, 1.0, 1.0),
            (0.1, -1.0, 1.0),
            (0.2, 1.0, 0.0),
            (f64::NAN, 1.0, 1.0),
        ]);
        assert_eq!(first_bad_row(exec, &p, true), Some((1, "density", -1.0)));
        assert_eq!(
            first_bad_row(exec, &p, false),
            Some((2, "internal_energy", 0.0))
        );
        let p = particles(&[(0.0, 1.0, 1.0), (f64::INFINITY, 1.0, 1.0)]);
        assert_eq!(
            first_bad_row(exec, &p, true),
            Some((1, "position", f64::INFINITY))
        );
        assert_eq!(
            first_bad_row(exec, &particles(&[(0.0, 1.0, 1.0)]), true),
            None
        );
    }

    #[test]
    fn the_equation_of_state_fills_only_the_rows_asked_for() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut p = particles(&[(0.0, 2.0, 1.5), (0.1, 1.0, 3.0)]);
        let gas = IdealGas::new(5.0 / 3.0).unwrap();
        equation_of_state(Exec::new(&pool, 2), &gas, &mut p, 1);
        assert_eq!(p.pressure[0], 0.0);
        assert!((p.pressure[1] - 2.0).abs() < 1e-15);
        assert!((p.sound_speed[1] - (5.0f64 / 3.0 * 2.0).sqrt()).abs() < 1e-15);
    }
}
