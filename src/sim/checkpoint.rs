//! A simulation's whole state as a checkpoint payload, and a simulation
//! rebuilt from one that continues bit for bit as the original would have.
//!
//! Besides the configuration (gas, box, boundaries, scheme) and every
//! particle column in row order, the payload holds what the step carries
//! from one step to the next: the time, the step count (it schedules the
//! reordering by cell), the id counter and the boundaries' counters, the
//! boundaries' resolved state (Monaghan wall forces, inflow buffer depth),
//! the leapfrog's kept rates and work rates, the scheme's own state (its
//! last force pass's max|μ| and packed rows, the last Δt), and h as the
//! last pair lists were built with it — the lists and the cell list are
//! rebuilt from that, in the same order. The external acceleration is the
//! host's (it may be a callback): it is not stored, only whether there was
//! one, and the host passes it again.

use super::Sim;
use crate::boundary::{Boundaries, BoundaryKind, InflowState, Repulsion, Resolved, WallForce};
use crate::domain::Domain;
use crate::eos::IdealGas;
use crate::hydro::{Rates, SchemeConfig};
use crate::io::checkpoint::{CheckpointFile, Decoder, Encoder};
use crate::math::Vector;
use crate::particles::{Kind, Particles};
use crate::partition::{owned_column, Partition, OWNED};
use crate::potential::ExternalAcceleration;
use crate::{Error, Result};
use std::path::Path;

/// The library version written into every checkpoint.
const LIBRARY_VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a resumed simulation was built with besides its state.
pub struct Resumed<const D: usize> {
    pub sim: Sim<D>,
    /// The text the host stored with [`Sim::save_checkpoint`].
    pub host: String,
    /// The saved simulation had an external acceleration.
    pub had_external: bool,
}

impl<const D: usize> Sim<D> {
    /// The whole state (see the module doc) as a checkpoint, with `host`
    /// (any text the host needs to resume: the CLI keeps its scene there).
    /// The simulation is prepared first if it was not.
    /// A part of a distributed run is saved by [`Sim::part_checkpoint`]
    /// (its rows are one rank's share and copies): refused here.
    pub fn checkpoint(&mut self, host: &str) -> Result<CheckpointFile> {
        if self.is_partitioned() {
            return Err(Error::NotReady(
                "one part of a distributed run is saved with its partition \
                 (Sim::part_checkpoint), not as a whole simulation"
                    .into(),
            ));
        }
        self.prepare()?;
        Ok(CheckpointFile {
            dimension: D,
            library_version: LIBRARY_VERSION.into(),
            payload: self.checkpoint_payload(host),
        })
    }

    /// The checkpoint of one part of a distributed run: every row it holds
    /// (its own, the copies and their [`crate::partition::OWNED`] column,
    /// so that the next step sums in the same order) and, in a section
    /// `part` at the end, [`crate::partition::Partition::save`]'s bytes.
    /// Collective when the part is not prepared yet (preparing exchanges).
    /// Resumed by [`Sim::from_part_checkpoint`] only.
    pub fn part_checkpoint(&mut self, host: &str) -> Result<CheckpointFile> {
        if !self.is_partitioned() {
            return Err(Error::NotReady(
                "not a part of a distributed run: save it with Sim::checkpoint".into(),
            ));
        }
        self.prepare()?;
        let mut payload = self.checkpoint_payload(host);
        let part = self
            .partition
            .as_ref()
            .map(|p| p.save())
            .unwrap_or_default();
        let mut e = Encoder { bytes: payload };
        e.section("part");
        e.bytes(&part);
        payload = e.bytes;
        Ok(CheckpointFile {
            dimension: D,
            library_version: LIBRARY_VERSION.into(),
            payload,
        })
    }

    /// [`Sim::checkpoint`] written atomically to `path`.
    pub fn save_checkpoint(&mut self, path: &Path, host: &str) -> Result<()> {
        self.checkpoint(host)?.write(path)
    }

    /// The payload of [`Sim::checkpoint`] (of a prepared simulation).
    fn checkpoint_payload(&self, host: &str) -> Vec<u8> {
        let mut e = Encoder::default();
        e.section("host");
        e.str(host);
        self.encode_config(&mut e);

        e.section("clock");
        e.f64(self.time);
        e.u64(self.steps);
        e.u64(self.next_id);
        e.u64(self.created);
        e.u64(self.removed);
        e.u64(self.reflections.count as u64);
        e.f64(self.reflections.deepest);
        e.u64(self.gas as u64);
        e.bool(self.rates_valid);
        e.bool(self.external.is_some());

        let p = &self.particles;
        e.section("particles");
        e.u64s(&p.id);
        e.bytes(&p.kind.iter().map(|&k| k as u8).collect::<Vec<_>>());
        e.vectors(&p.position);
        e.vectors(&p.velocity);
        for column in [
            &p.mass,
            &p.density,
            &p.internal_energy,
            &p.pressure,
            &p.sound_speed,
            &p.smoothing_length,
        ] {
            e.f64s(column);
        }
        e.u64(p.extra.len() as u64);
        for c in &p.extra {
            e.str(c.spec.name);
            e.f64s(&c.values);
        }

        e.section("lists");
        e.f64(self.pairs.reach());
        e.f64s(&self.list_h);

        e.section("rates");
        let rates: Vec<f64> = self
            .rates
            .iter()
            .flat_map(|r| {
                r.acceleration
                    .iter()
                    .copied()
                    .chain([r.density_rate, r.energy_rate, r.heat_rate])
            })
            .collect();
        e.f64s(&rates);
        let carried = self.kick.carried();
        e.option_f64(carried.map(|(dt, _)| dt));
        let work: Vec<f64> =
            carried.map_or(Vec::new(), |(_, w)| w.iter().flatten().copied().collect());
        e.f64s(&work);

        e.section("scheme");
        let state = self.scheme.state();
        e.u64(state.len() as u64);
        for (name, values) in &state {
            e.str(name);
            e.f64s(values);
        }
        e.bytes
    }

    /// Gas, box, boundaries (with what they resolved) and scheme.
    fn encode_config(&self, e: &mut Encoder) {
        e.section("config");
        e.f64(self.eos.gamma);
        let domain = &self.boundaries.domain;
        e.vector(&domain.lo);
        e.vector(&domain.hi);
        let b = &self.boundaries.kinds;
        let code = |k: BoundaryKind| BoundaryKind::ALL.iter().position(|&c| c == k).unwrap() as u8;
        for a in 0..D {
            e.u8(code(b.low[a]));
            e.u8(code(b.high[a]));
            e.bool(b.inflow[a].is_some());
            let inflow = b.inflow[a].unwrap_or(InflowState {
                density: 0.0,
                pressure: 0.0,
                velocity: Vector::<D>::zeros(),
            });
            e.f64(inflow.density);
            e.f64(inflow.pressure);
            e.vector(&inflow.velocity);
            let r = &b.repulsion[a];
            e.option_f64(r.strength);
            e.option_f64(r.range);
            e.u32(r.p1);
            e.u32(r.p2);
        }
        let scheme = self.scheme.config().to_toml();
        e.str(&scheme);
        let resolved = self.boundaries.resolved();
        e.bool(resolved.monaghan.is_some());
        for side in resolved.monaghan.iter().flatten().flatten() {
            e.f64(side.strength);
            e.f64(side.range);
            e.u32(side.p1 as u32);
            e.u32(side.p2 as u32);
        }
        for depth in resolved.inflow_depth {
            e.f64(depth);
        }
    }

    /// The simulation saved in `file`, with the host's external
    /// acceleration `external` if it had one (refused when the checkpoint
    /// had one and none is given, or the other way round). The thread pool
    /// is the default one (see [`Sim::set_threads`]); results do not depend on it.
    pub fn from_checkpoint(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
    ) -> Result<Resumed<D>> {
        Self::from_checkpoint_with(file, external, false)
    }

    /// [`Sim::from_checkpoint`]; with `awaiting`, a missing external
    /// acceleration is not refused.
    fn from_checkpoint_with(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
        awaiting: bool,
    ) -> Result<Resumed<D>> {
        match Self::decode_file(file, external, awaiting)? {
            (resumed, None) => Ok(resumed),
            (_, Some(_)) => Err(Error::checkpoint(
                "checkpoint",
                "it holds one part of a distributed run: resume it on as many ranks \
                 (sphgas-mpi run --restart)",
            )),
        }
    }

    /// One part of a distributed run saved by [`Sim::part_checkpoint`]:
    /// `resume` makes its partition again from the resumed rows and the
    /// bytes [`crate::partition::Partition::save`] gave (and may refuse
    /// them, for instance on another number of ranks). The part continues
    /// bit for bit as it would have.
    pub fn from_part_checkpoint(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
        resume: impl FnOnce(&Sim<D>, &[u8]) -> Result<Box<dyn Partition<D>>>,
    ) -> Result<Resumed<D>> {
        Self::part_from(file, external, false, resume)
    }

    /// [`Sim::from_part_checkpoint`] for a host that sets the external
    /// acceleration again afterwards (as
    /// [`Sim::from_checkpoint_awaiting_external`]).
    pub fn from_part_checkpoint_awaiting_external(
        file: &CheckpointFile,
        resume: impl FnOnce(&Sim<D>, &[u8]) -> Result<Box<dyn Partition<D>>>,
    ) -> Result<Resumed<D>> {
        let mut resumed = Self::part_from(file, None, true, resume)?;
        resumed.sim.external_expected = resumed.had_external;
        Ok(resumed)
    }

    fn part_from(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
        awaiting: bool,
        resume: impl FnOnce(&Sim<D>, &[u8]) -> Result<Box<dyn Partition<D>>>,
    ) -> Result<Resumed<D>> {
        let (mut resumed, part) = Self::decode_file(file, external, awaiting)?;
        let Some(bytes) = part else {
            return Err(Error::checkpoint(
                "checkpoint",
                "it holds a whole simulation, not one part of a distributed run",
            ));
        };
        let partition = resume(&resumed.sim, &bytes)?;
        resumed.sim.partition = Some(partition);
        resumed.sim.count_owned_gas()?;
        Ok(resumed)
    }

    /// The simulation in `file` and, if it is one part of a distributed
    /// run, its partition's bytes.
    fn decode_file(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
        awaiting: bool,
    ) -> Result<(Resumed<D>, Option<Vec<u8>>)> {
        let what = "checkpoint";
        if file.dimension != D {
            return Err(Error::checkpoint(
                what,
                format!("it holds a {}D simulation, not {D}D", file.dimension),
            ));
        }
        Self::decode(file, external, awaiting).map_err(|reason| match reason {
            Decoded::Bad(reason) => Error::checkpoint(what, reason),
            Decoded::Engine(e) => e,
        })
    }

    /// As [`Sim::from_checkpoint`] for a host that sets the external
    /// acceleration again after the simulation exists (the C API): if the
    /// checkpoint had one, the simulation refuses to step until
    /// [`Sim::set_external_acceleration`] gives it, which then keeps the
    /// saved rates (the same body force, by the caller's promise).
    pub fn from_checkpoint_awaiting_external(file: &CheckpointFile) -> Result<Resumed<D>> {
        let mut resumed = Self::from_checkpoint_with(file, None, true)?;
        resumed.sim.external_expected = resumed.had_external;
        Ok(resumed)
    }

    /// [`Sim::from_checkpoint`] of the file at `path`.
    pub fn load_checkpoint(
        path: &Path,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
    ) -> Result<Resumed<D>> {
        let file = CheckpointFile::read(path)?;
        Self::from_checkpoint(&file, external).map_err(|e| e.in_checkpoint_file(path))
    }

    fn decode(
        file: &CheckpointFile,
        external: Option<Box<dyn ExternalAcceleration<D>>>,
        awaiting: bool,
    ) -> std::result::Result<(Resumed<D>, Option<Vec<u8>>), Decoded> {
        let mut d = Decoder::new(&file.payload);
        d.section("host")?;
        let host = d.str()?;
        let mut sim = decode_config::<D>(&mut d)?;

        d.section("clock")?;
        let time = d.f64()?;
        let steps = d.u64()?;
        let next_id = d.u64()?;
        let created = d.u64()?;
        let removed = d.u64()?;
        let reflected = d.u64()? as usize;
        let deepest = d.f64()?;
        let gas = d.u64()? as usize;
        let rates_valid = d.bool()?;
        let had_external = d.bool()?;
        match (had_external, external.is_some()) {
            (true, false) if !awaiting => {
                return Err(Decoded::Bad(
                    "it was written with an external acceleration: pass it again".into(),
                ))
            }
            (false, true) => {
                return Err(Decoded::Bad(
                    "it was written without an external acceleration, one was given".into(),
                ))
            }
            _ => {}
        }

        d.section("particles")?;
        let id = d.u64s()?;
        let n = id.len();
        if gas == 0 || gas > n {
            return Err(Decoded::Bad(d.error(format!("{gas} gas rows of {n}"))));
        }
        let kind = d
            .column_of("kind", n, |d| d.bytes())?
            .into_iter()
            .map(|c| Kind::from_code(c).ok_or_else(|| d.error(format!("particle kind {c}"))))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        if kind[..gas].iter().any(|k| !k.is_gas()) || kind[gas..].iter().any(|k| k.is_gas()) {
            return Err(Decoded::Bad(d.error("gas rows are not first")));
        }
        let mut p = Particles::<D> {
            id,
            kind,
            position: d.column_of("position", n, |d| d.vectors())?,
            velocity: d.column_of("velocity", n, |d| d.vectors())?,
            ..Particles::default()
        };
        for column in [
            &mut p.mass,
            &mut p.density,
            &mut p.internal_energy,
            &mut p.pressure,
            &mut p.sound_speed,
            &mut p.smoothing_length,
        ] {
            *column = d.column_of("a scalar column", n, |d| d.f64s())?;
        }
        // The scheme's columns in order; a part of a distributed run has
        // the `owned` column too (wherever its partition added it).
        let extra = d.u64()? as usize;
        let specs = sim.scheme.columns().to_vec();
        let is_part = extra == specs.len() + 1;
        if extra != specs.len() && !is_part {
            return Err(Decoded::Bad(d.error(format!(
                "{extra} scheme columns, the scheme has {}",
                specs.len()
            ))));
        }
        let mut next = specs.iter();
        for _ in 0..extra {
            let name = d.str()?;
            let spec = if is_part && name == OWNED && p.column(OWNED).is_none() {
                owned_column()
            } else {
                match next.next() {
                    Some(spec) if spec.name == name => *spec,
                    Some(spec) => {
                        return Err(Decoded::Bad(d.error(format!(
                            "column `{name}` where the scheme has `{}`",
                            spec.name
                        ))))
                    }
                    None => {
                        return Err(Decoded::Bad(
                            d.error(format!("column `{name}` beyond the scheme's")),
                        ))
                    }
                }
            };
            let k = p.add_column(spec);
            p.extra[k].values = d.column_of(spec.name, n, |d| d.f64s())?;
        }

        d.section("lists")?;
        let reach = d.f64()?;
        let list_h = d.column_of("list h", n, |d| d.f64s())?;

        d.section("rates")?;
        let width = D + 3;
        let flat = d.column_of("rates", n * width, |d| d.f64s())?;
        let rates: Vec<Rates<D>> = flat
            .chunks_exact(width)
            .map(|r| Rates {
                acceleration: Vector::<D>::from_fn(|a, _| r[a]),
                density_rate: r[D],
                energy_rate: r[D + 1],
                heat_rate: r[D + 2],
            })
            .collect();
        let carried_dt = d.option_f64()?;
        let work = d.f64s()?;
        let carried = match carried_dt {
            Some(dt) if work.len() == 2 * n => {
                Some((dt, work.chunks_exact(2).map(|w| [w[0], w[1]]).collect()))
            }
            Some(_) => return Err(Decoded::Bad(d.error("work rates of another row count"))),
            None => None,
        };

        d.section("scheme")?;
        sim.particles = p;
        sim.gas = gas;
        sim.scheme.prepare(&sim.particles, &sim.eos);
        let entries = d.u64()?;
        for _ in 0..entries {
            let name = d.str()?;
            let values = d.f64s()?;
            sim.scheme
                .set_state(&name, &values)
                .map_err(|e| Decoded::Bad(d.error(e)))?;
        }
        let part = if is_part {
            d.section("part")?;
            Some(d.bytes()?)
        } else {
            None
        };
        d.finish()?;

        sim.time = time;
        sim.steps = steps;
        sim.next_id = next_id;
        sim.created = created;
        sim.removed = removed;
        sim.reflections.count = reflected;
        sim.reflections.deepest = deepest;
        sim.boundary_ready = true;
        sim.k1 = rates.clone();
        sim.rates = rates;
        sim.kick.set_carried(carried);
        sim.external = external;
        // The lists as they were built: from h of that moment (which
        // `rebuild_lists` keeps in `list_h`); then the particles' own h.
        let h = std::mem::replace(&mut sim.particles.smoothing_length, list_h);
        sim.rebuild_lists(reach).map_err(Decoded::Engine)?;
        sim.particles.smoothing_length = h;
        sim.rates_valid = rates_valid;
        sim.prepared = true;
        Ok((
            Resumed {
                sim,
                host,
                had_external,
            },
            part,
        ))
    }
}

/// Why a payload could not be used.
enum Decoded {
    /// Malformed or inconsistent: the reason.
    Bad(String),
    /// The engine refused what it holds (a configuration that does not validate).
    Engine(Error),
}

impl From<String> for Decoded {
    fn from(reason: String) -> Self {
        Decoded::Bad(reason)
    }
}

/// A simulation without particles, of the configuration that
/// [`Sim::encode_config`] wrote, its boundaries' resolved state put back.
fn decode_config<const D: usize>(d: &mut Decoder) -> std::result::Result<Sim<D>, Decoded> {
    d.section("config")?;
    let gamma = d.f64()?;
    let lo = d.vector::<D>()?;
    let hi = d.vector::<D>()?;
    let mut b = Boundaries::<D>::default();
    let kind = |d: &mut Decoder| -> std::result::Result<BoundaryKind, String> {
        let code = d.u8()?;
        BoundaryKind::ALL
            .get(code as usize)
            .copied()
            .ok_or_else(|| d.error(format!("boundary kind {code}")))
    };
    for a in 0..D {
        b.low[a] = kind(d)?;
        b.high[a] = kind(d)?;
        let has_inflow = d.bool()?;
        let inflow = InflowState {
            density: d.f64()?,
            pressure: d.f64()?,
            velocity: d.vector::<D>()?,
        };
        b.inflow[a] = has_inflow.then_some(inflow);
        b.repulsion[a] = Repulsion {
            strength: d.option_f64()?,
            range: d.option_f64()?,
            p1: d.u32()?,
            p2: d.u32()?,
        };
    }
    let text = d.str()?;
    let scheme: SchemeConfig = toml::from_str(&text)
        .map_err(|e| d.error(format!("the scheme does not read back: {e}")))?;
    let has_monaghan = d.bool()?;
    let monaghan = if has_monaghan {
        let mut forces = [[WallForce::default(); 2]; D];
        for side in forces.iter_mut().flatten() {
            *side = WallForce {
                strength: d.f64()?,
                range: d.f64()?,
                p1: d.u32()? as i32,
                p2: d.u32()? as i32,
            };
        }
        Some(forces)
    } else {
        None
    };
    let mut inflow_depth = [0.0; D];
    for depth in &mut inflow_depth {
        *depth = d.f64()?;
    }
    let engine = |e: Error| Decoded::Engine(e);
    let gas = IdealGas::new(gamma).map_err(engine)?;
    let domain = Domain::new(lo, hi).map_err(engine)?;
    let mut sim = Sim::<D>::new(gas, domain, b, scheme).map_err(engine)?;
    sim.boundaries.set_resolved(Resolved {
        monaghan,
        inflow_depth,
    });
    Ok(sim)
}
