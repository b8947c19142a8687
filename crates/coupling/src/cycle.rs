//! The coupling cycle with subcycling (seed Eq. 9).

use crate::faces::{FaceLoads, PressureReference, SolidBoundary};
use crate::schedule::InjectionSchedule;
use crate::{CouplingError, FluidModel, FluidStep, SolidModel, substeps};
#[cfg(feature = "parallel")]
use std::sync::atomic::{AtomicBool, Ordering};

/// Which side takes several substeps per cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subcycling {
    /// The solid has the smaller stable step and takes `n` substeps per fluid step.
    Solid(u64),
    /// The fluid has the smaller stable step and takes `n` substeps per solid step.
    Fluid(u64),
}

/// How the solid sees the fluid's loads while it subcycles under one fluid step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadInterpolation {
    /// Hold the fluid's newest loads over the solid substeps.
    Hold,
    /// Interpolate linearly from the previous to the newest loads (evaluated at substep
    /// midpoints, so the impulse is the trapezoid of the two).
    Linear,
}

/// How a subcycling fluid (the solid's step split into n fluid substeps) follows the solid's
/// step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FluidSubsteps {
    /// At every substep the faces interpolated to its end (chord velocities) and the loads
    /// evaluated; the solid takes their average (default).
    #[default]
    Interpolated,
    /// At every substep the faces interpolated to its end, but the loads of the last substep
    /// only ([`FluidModel::advance_without_loads`] before it): the load evaluations per solid
    /// step fall from n to 1, and the solid takes a sample of the loads instead of their
    /// average.
    LastLoads,
}

/// The fluid's substeps: the loads averaged over them and each one's injected volume.
type Substeps = Result<(Option<FaceLoads>, Vec<f64>), CouplingError>;

/// What runs the fluid's substeps (as `CouplingCycle::fluid_substeps`) and finishes the
/// solid's step: the solid, the fluid, the configuration, the faces at the start and end of
/// the step, (t0, dt, n).
type Overlap<S, F> = fn(
    &mut S,
    &mut F,
    &CycleConfig,
    (&SolidBoundary, &SolidBoundary),
    (f64, f64, u64),
) -> (Substeps, Result<(), <S as SolidModel>::Error>);

/// Settings of a [`CouplingCycle`].
#[derive(Debug, Clone, PartialEq)]
pub struct CycleConfig {
    /// Largest macro step (s); the macro step is min(slow side's stable step, this).
    pub max_step: f64,
    /// Injection schedule Q(t) at the well.
    pub schedule: InjectionSchedule,
    /// Absolute or net pressure for the solid.
    pub pressure_reference: PressureReference,
    /// Loads seen by a subcycling solid.
    pub load_interpolation: LoadInterpolation,
    /// How a subcycling fluid follows the solid's step.
    pub fluid_substeps: FluidSubsteps,
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleReport {
    /// Time at the end of the cycle (s).
    pub time: f64,
    /// Macro step (s).
    pub dt: f64,
    /// Which side subcycled and by how much.
    pub subcycling: Subcycling,
    /// Well volume injected this cycle (m²).
    pub injected: f64,
    /// Impulse per unit depth the fluid delivered to the solid this cycle (N·s/m), Σ F dt.
    pub impulse_to_solid: [f64; 2],
    /// Whether the solid's crack topology changed during the cycle (no interpolation then).
    pub topology_changed: bool,
}

/// The staggered solid–fluid cycle.
///
/// The side with the larger stable step is slow and sets the macro step Δt; the fast side takes
/// n = ⌊Δt/Δt_fast⌋ + 1 substeps of Δt/n (seed Eq. 9), each safely below its stable step.
///
/// * **Solid fast** (seed's FEM–LBM case): the fluid steps first, seeing the faces the solid
///   predicts for the end of the step under its held loads ([`SolidModel::predicted_boundary`];
///   by default x + Δt·v) and the solid's response to its load change
///   ([`SolidModel::response_time2`]); the solid then subcycles with the fluid loads held or
///   interpolated between the previous and new loads.
/// * **Fluid fast** (soft solids): the solid steps first under the impulse-averaged loads of the
///   previous cycle, L̄ = Σ dtₖ Lₖ / Δt; the fluid then subcycles seeing the faces interpolated
///   between the solid's states at the start and end of the step (chord velocities).
///
/// Either way the fast side's loads reach the slow side impulse-averaged and the slow side's
/// boundary data reach the fast side interpolated; [`CycleReport`] says which side subcycled.
pub struct CouplingCycle<S: SolidModel, F: FluidModel> {
    /// The solid.
    pub solid: S,
    /// The fluid.
    pub fluid: F,
    cfg: CycleConfig,
    time: f64,
    loads_next: Option<FaceLoads>,
    /// Whether a cycle has run (after one, the fluid has been handed faces).
    fluid_has_faces: bool,
    injected: f64,
    impulse: [f64; 2],
    lockstep: bool,
}

impl<S: SolidModel, F: FluidModel> CouplingCycle<S, F> {
    /// A cycle starting at t = 0.
    pub fn new(solid: S, fluid: F, cfg: CycleConfig) -> Result<Self, CouplingError> {
        if !(cfg.max_step > 0.0 && cfg.max_step.is_finite()) {
            return Err(CouplingError::TimeStep {
                field: "max_step",
                value: cfg.max_step,
            });
        }
        Ok(Self {
            solid,
            fluid,
            cfg,
            time: 0.0,
            loads_next: None,
            fluid_has_faces: false,
            injected: 0.0,
            impulse: [0.0; 2],
            lockstep: false,
        })
    }

    /// Lockstep mode (default off): both sides take the same step Δt = min(Δt_solid, Δt_fluid,
    /// `max_step`), the fluid first on the solid's predicted faces with the solid's response to
    /// one step ([`SolidModel::response_time2`] with one weight), then **one** solid step
    /// (reported as `Subcycling::Solid(1)`). This bypasses Eq. 9's n ≥ 2: for an explicit solid
    /// near its stability limit the face nodes' response to a load change over n ≥ 2 substeps
    /// depends on their stiffness, (ωh)² ≈ 2.5, and the inertia-only response h² Σθ(n−k−½)
    /// overstates it several-fold (it even changes sign for (ωh)² > 3), which destabilises a
    /// stiff implicit fluid. Over one step the response is inertial only, hence exact.
    pub fn with_lockstep(mut self, on: bool) -> Self {
        self.lockstep = on;
        self
    }
    /// Whether lockstep mode is on.
    pub fn lockstep(&self) -> bool {
        self.lockstep
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Total injected well volume (m²).
    pub fn injected(&self) -> f64 {
        self.injected
    }
    /// Total impulse per unit depth delivered to the solid (N·s/m).
    pub fn impulse_to_solid(&self) -> [f64; 2] {
        self.impulse
    }
    /// The configuration.
    pub fn config(&self) -> &CycleConfig {
        &self.cfg
    }

    fn step_check(field: &'static str, v: f64) -> Result<f64, CouplingError> {
        if v > 0.0 && !v.is_nan() {
            Ok(v)
        } else {
            Err(CouplingError::TimeStep { field, value: v })
        }
    }

    /// Fluid loads on `b`, converted to the solid's pressure reference.
    fn fluid_loads(&self, b: &SolidBoundary) -> Result<FaceLoads, CouplingError> {
        Self::loads_of(&self.fluid, &self.cfg, b)
    }

    /// [`CouplingCycle::fluid_loads`] of a given fluid and configuration.
    fn loads_of(
        fluid: &F,
        cfg: &CycleConfig,
        b: &SolidBoundary,
    ) -> Result<FaceLoads, CouplingError> {
        let mut l = fluid
            .loads(b)
            .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
        cfg.pressure_reference.to_solid(&mut l, b);
        Ok(l)
    }

    /// The fluid's `n` substeps over [t0, t0 + dt] when the fluid subcycles: the faces
    /// interpolated from `start` to `end` (`end` itself if their shapes differ), the well rate
    /// of each substep; returns the loads on `end` averaged over the substeps (with
    /// [`FluidSubsteps::LastLoads`]: the last substep's loads) and
    /// each substep's injected volume (added to the total in order by the caller).
    #[allow(clippy::too_many_arguments)]
    fn fluid_substeps(
        fluid: &mut F,
        cfg: &CycleConfig,
        start: &SolidBoundary,
        end: &SolidBoundary,
        t0: f64,
        dt: f64,
        n: u64,
    ) -> Substeps {
        let interp = start.same_shape(end);
        let h = dt / n as f64;
        let mut avg: Option<FaceLoads> = None;
        let mut injected = Vec::with_capacity(n as usize);
        let last_loads = cfg.fluid_substeps == FluidSubsteps::LastLoads;
        for k in 0..n {
            let ta = t0 + k as f64 * h;
            let q = cfg.schedule.mean_rate(ta, ta + h);
            let b = if interp {
                start.interpolate(end, (k + 1) as f64 / n as f64)
            } else {
                end.clone()
            };
            fluid
                .update_geometry(
                    &b,
                    &FluidStep {
                        dt: h,
                        response_time2: 0.0,
                    },
                )
                .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
            injected.push(q * h);
            if last_loads && k + 1 < n {
                fluid
                    .advance_without_loads(h, q)
                    .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
                continue;
            }
            fluid
                .advance(h, q)
                .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
            let l = Self::loads_of(fluid, cfg, end)?;
            let w = if last_loads { 1.0 } else { 1.0 / n as f64 };
            match avg.as_mut() {
                None => {
                    let mut a = l;
                    a.scale(w);
                    avg = Some(a);
                }
                Some(a) => {
                    if !a.same_shape(&l) {
                        return Err(CouplingError::LoadShape);
                    }
                    a.axpby(1.0, w, &l);
                }
            }
        }
        Ok((avg, injected))
    }

    /// Runs one cycle.
    pub fn step(&mut self) -> Result<CycleReport, CouplingError> {
        self.step_inner(None)
    }

    /// One cycle; `overlap`, if given, runs the fluid's substeps and the rest of a solid step
    /// that [`SolidModel::begin_advance`] left unfinished (possibly at once, on two threads).
    fn step_inner(&mut self, overlap: Option<Overlap<S, F>>) -> Result<CycleReport, CouplingError> {
        let dts = Self::step_check("solid stable_time_step", self.solid.stable_time_step())?;
        let dtf = Self::step_check("fluid stable_time_step", self.fluid.stable_time_step())?;
        let t0 = self.time;
        let start = self.solid.boundary();
        let mut impulse = [0.0; 2];
        let topology_changed;
        let (dt, sub) = if dts < dtf || self.lockstep {
            // solid fast: fluid first on the extrapolated faces, then solid substeps
            // (lockstep: one solid step per fluid step)
            let (dt, n) = if self.lockstep {
                (dts.min(dtf).min(self.cfg.max_step), 1)
            } else {
                let dt = dtf.min(self.cfg.max_step);
                (dt, substeps(dt, dts)?)
            };
            let q = self.cfg.schedule.mean_rate(t0, t0 + dt);
            let h = dt / n as f64;
            let theta: Vec<f64> = (0..n)
                .map(|k| match self.cfg.load_interpolation {
                    LoadInterpolation::Hold => 1.0,
                    LoadInterpolation::Linear => (k as f64 + 0.5) / n as f64,
                })
                .collect();
            let response_time2 = self.solid.response_time2(h, &theta);
            // the faces the solid reaches under the loads it holds; the fluid adds its own change
            let pred = self.solid.predicted_boundary(h, n);
            self.fluid
                .update_geometry(&pred, &FluidStep { dt, response_time2 })
                .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
            self.fluid
                .advance(dt, q)
                .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
            self.injected += q * dt;
            let new = self.fluid_loads(&start)?;
            let prev = match self.loads_next.take() {
                Some(p) if p.same_shape(&new) => p,
                _ => new.clone(),
            };
            let mut cur = new.clone();
            for k in 0..n {
                if self.cfg.load_interpolation == LoadInterpolation::Linear {
                    let th = (k as f64 + 0.5) / n as f64;
                    cur.clone_from(&prev);
                    cur.axpby(1.0 - th, th, &new);
                }
                let b = self.solid.boundary();
                let r = cur.resultant(&b);
                impulse[0] += h * r[0];
                impulse[1] += h * r[1];
                self.solid
                    .apply_loads(&cur)
                    .map_err(|e| CouplingError::Solid(Box::new(e)))?;
                self.solid
                    .advance(h)
                    .map_err(|e| CouplingError::Solid(Box::new(e)))?;
            }
            topology_changed = !self.solid.boundary().same_shape(&start);
            self.loads_next = Some(new);
            (dt, Subcycling::Solid(n))
        } else {
            // fluid fast: solid first with the averaged loads, then fluid substeps
            let dt = dts.min(self.cfg.max_step);
            let n = substeps(dt, dtf)?;
            if !self.fluid_has_faces {
                // the solid steps first here: a fluid that has never seen the faces has no
                // loads to give (both adapters return zeros then), which would release a
                // pre-loaded crack for one step; hand it the current faces first
                self.fluid
                    .update_geometry(
                        &start,
                        &FluidStep {
                            dt: dt / n as f64,
                            response_time2: 0.0,
                        },
                    )
                    .map_err(|e| CouplingError::Fluid(Box::new(e)))?;
            }
            let loads = match self.loads_next.take() {
                Some(l) if l.cracks.len() == start.cracks.len() => l,
                _ => self.fluid_loads(&start)?,
            };
            let r = loads.resultant(&start);
            impulse[0] += dt * r[0];
            impulse[1] += dt * r[1];
            self.solid
                .apply_loads(&loads)
                .map_err(|e| CouplingError::Solid(Box::new(e)))?;
            let solid_err = |e: S::Error| CouplingError::Solid(Box::new(e));
            let open = match overlap {
                Some(_) => self.solid.begin_advance(dt).map_err(solid_err)?,
                None => {
                    self.solid.advance(dt).map_err(solid_err)?;
                    false
                }
            };
            let end = self.solid.boundary();
            topology_changed = !start.same_shape(&end);
            let (avg, injected) = match overlap {
                Some(run) if open => {
                    let (fluid, finished) = run(
                        &mut self.solid,
                        &mut self.fluid,
                        &self.cfg,
                        (&start, &end),
                        (t0, dt, n),
                    );
                    finished.map_err(solid_err)?;
                    fluid?
                }
                _ => Self::fluid_substeps(&mut self.fluid, &self.cfg, &start, &end, t0, dt, n)?,
            };
            for q in injected {
                self.injected += q;
            }
            self.loads_next = avg;
            (dt, Subcycling::Fluid(n))
        };
        // either branch handed the fluid faces at least once
        self.fluid_has_faces = true;
        self.time = t0 + dt;
        self.impulse[0] += impulse[0];
        self.impulse[1] += impulse[1];
        Ok(CycleReport {
            time: self.time,
            dt,
            subcycling: sub,
            injected: self.cfg.schedule.volume(t0, t0 + dt),
            impulse_to_solid: impulse,
            topology_changed,
        })
    }
}

#[cfg(feature = "parallel")]
impl<S: SolidModel + Send, F: FluidModel + Send> CouplingCycle<S, F> {
    /// [`CouplingCycle::step`] with, when the fluid subcycles, the fluid's substeps and the
    /// second part of the solid's step run at once (rayon `join`: the calling thread steps the
    /// fluid, another thread of the pool, if one is free, finishes the solid).
    ///
    /// The fluid subcycles on the faces interpolated between the solid's start and end
    /// positions, with chord velocities: it needs the end positions only, which an explicit
    /// solid has as soon as it has updated its displacement ([`SolidModel::begin_advance`]),
    /// before the forces, insertions and energies of the rest of its step. The two parts touch
    /// disjoint state, so the results are bit-identical to [`CouplingCycle::step`]'s whatever
    /// the number of threads. A solid step that changes the faces' shape (an insertion) is
    /// finished first, as in `step`; so is the first cycle and any cycle where the solid
    /// subcycles.
    pub fn step_overlapped(&mut self) -> Result<CycleReport, CouplingError> {
        self.step_inner(Some(Self::finish_beside_fluid))
    }

    fn finish_beside_fluid(
        solid: &mut S,
        fluid: &mut F,
        cfg: &CycleConfig,
        (start, end): (&SolidBoundary, &SolidBoundary),
        (t0, dt, n): (f64, f64, u64),
    ) -> (Substeps, Result<(), S::Error>) {
        // the fluid is offered to another thread (each side's state then stays in one core's
        // caches from cycle to cycle: the solid's begin and finish on the caller's); the caller
        // finishes the solid, then waits spinning — taking the fluid itself if no thread took
        // it — rather than sleeping on a latch, whose wake-up costs tens of µs on the ≈ 1 ms
        // cycle
        let done = AtomicBool::new(false);
        let mut fluid_result = None;
        let solid_result = rayon::scope(|s| {
            s.spawn(|_| {
                fluid_result = Some(Self::fluid_substeps(fluid, cfg, start, end, t0, dt, n));
                done.store(true, Ordering::Release);
            });
            let r = solid.finish_advance();
            while !done.load(Ordering::Acquire) {
                if let Some(rayon::Yield::Idle) | None = rayon::yield_now() {
                    std::hint::spin_loop();
                }
            }
            r
        });
        let fluid_result =
            fluid_result.expect("rayon::scope returns after its spawned job has run");
        (fluid_result, solid_result)
    }
}
