//! The cubic-law fluid of hydrofrac-lubrication as a [`FluidModel`] (feature `lubrication`).
//!
//! The crack holding the well (or crack 0) becomes the lubrication path: its mid-line stations
//! (midpoints of paired face nodes) give the arc lengths, the opening (x_upper − x_lower)·n with n
//! the mid-line's left normal gives the station apertures, and each cell's pressure acts on the
//! two face segments of that cell (+p n on the upper face, −p n on the lower, n the segment's
//! left normal). When the solid hands inverse lumped masses, the adapter passes the explicit
//! solid's compliance c = τ²(1/m₊ + 1/m₋)·(tributary length) to the fluid (0 at a station whose
//! two faces share one node, a crack tip, which the two faces' pressures cannot open), τ² being
//! [`FluidStep::response_time2`], which makes the staggered loop stable at the solid's step
//! (hydrofrac-lubrication docs). This needs the fluid to be the slow side (its `max_step` at
//! least the solid's stable step, so the solid subcycles): when the fluid subcycles, its loads
//! reach the solid only at the solid's next step, τ² = 0, and a stiff fluid is not stabilised.
//! When the stations change (crack growth), the fluid is regridded, carrying each cell's fluid
//! by the node ids of its end stations on either face (an insertion that duplicates a tip node
//! leaves one face's ids of the tip cell unchanged); new cells start empty.

use crate::faces::left_normal;
use crate::{FaceLoads, FluidModel, FluidStep, SolidBoundary};
use hydrofrac_lubrication::{
    Fluid, FrontModel, Geometry, LubricationConfig, LubricationError, LubricationSolver,
    StabilisationKind, Well,
};
use thiserror::Error;

/// Errors of the lubrication adapter.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LubricationAdapterError {
    /// Faces that cannot form a lubrication path.
    #[error("crack {crack}: {reason}")]
    Faces {
        /// The crack index.
        crack: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// An error of the lubrication solver.
    #[error(transparent)]
    Lubrication(#[from] LubricationError),
}

/// The lubrication fluid behind [`FluidModel`].
#[derive(Debug, Clone)]
pub struct LubricationFluid {
    fluid: Fluid,
    front: FrontModel,
    max_step: f64,
    half_model: bool,
    use_compliance: bool,
    pressure_stabilisation: f64,
    stabilisation_kind: StabilisationKind,
    station_cells: bool,
    normals: Vec<[f64; 2]>,
    tributary: Vec<f64>,
    /// Arc lengths of the stations (the station cells' nodes).
    nodes: Vec<f64>,
    shared: Vec<bool>,
    solver: Option<LubricationSolver>,
    crack: usize,
    keys: Vec<[(usize, usize); 2]>,
    apertures: Vec<f64>,
    compliance: Vec<f64>,
    inverse_masses: Vec<f64>,
    pending_fill: Option<f64>,
}

impl LubricationFluid {
    /// A fluid stepping at most `max_step` (s). `half_model`: the path starts at the well (a
    /// symmetry plane, which must be station 0) and takes half the total rate.
    pub fn new(
        fluid: Fluid,
        front: FrontModel,
        max_step: f64,
        half_model: bool,
    ) -> Result<Self, LubricationAdapterError> {
        if !(max_step > 0.0 && max_step.is_finite()) {
            return Err(LubricationError::NotPositive {
                field: "max_step",
                value: max_step,
            }
            .into());
        }
        Ok(Self {
            fluid,
            front,
            max_step,
            half_model,
            use_compliance: true,
            pressure_stabilisation: 0.0,
            stabilisation_kind: StabilisationKind::Jump,
            station_cells: false,
            normals: vec![],
            tributary: vec![],
            nodes: vec![],
            shared: vec![],
            solver: None,
            crack: 0,
            keys: vec![],
            apertures: vec![],
            compliance: vec![],
            inverse_masses: vec![],
            pending_fill: None,
        })
    }
    /// Whether to pass the solid's explicit compliance to the fluid (default true).
    pub fn with_compliance(mut self, on: bool) -> Self {
        self.use_compliance = on;
        self
    }
    /// The fluid's pressure-jump stabilisation factor β ≥ 0 (default 0), see
    /// `LubricationConfig::pressure_stabilisation`: it damps the cell-pressure checkerboard that
    /// the station compliance (and the FEM's half-and-half facet loads) cannot see.
    pub fn with_pressure_stabilisation(mut self, beta: f64) -> Self {
        self.pressure_stabilisation = beta;
        self
    }
    /// The form of the stabilisation flux (default `StabilisationKind::Jump`; see
    /// `LubricationConfig::stabilisation_kind`).
    pub fn with_stabilisation_kind(mut self, kind: StabilisationKind) -> Self {
        self.stabilisation_kind = kind;
        self
    }
    /// Station-centred cells (default false: one cell per face segment).
    ///
    /// With `true` each station k of the faces owns the dual cell between the midpoints of its
    /// two segments (half cells at the path ends), whose aperture is the station's opening,
    /// whose pressure acts on the station's two face nodes as lumped forces ±p_k ℓ_k n_k
    /// (ℓ_k the tributary length, n_k the mid-line normal; `CrackLoads::upper_nodal`), and whose
    /// compliance to the explicit solid is diagonal, c_k = τ²(1/m₊ + 1/m₋) ℓ_k. The pressure
    /// unknowns then sit where the solid's displacements are: no pressure mode is invisible to
    /// the solid (with segment cells and the FEM's half-and-half facet loads the cell
    /// checkerboard is, and needs [`LubricationFluid::with_pressure_stabilisation`]). The well
    /// is the well station's cell ([`Well::Cell`]). Transmissivity between two cells: the exact
    /// cubic law of the opening varying linearly between their stations
    /// (`Apertures::Nodal`).
    pub fn with_station_cells(mut self, on: bool) -> Self {
        self.station_cells = on;
        self
    }
    /// Whether the cells are centred on the stations.
    pub fn station_cells(&self) -> bool {
        self.station_cells
    }
    /// Fills the initial crack with fluid at pressure `p` (Pa) at the first geometry update.
    pub fn fill_initial_crack(mut self, p: f64) -> Self {
        self.pending_fill = Some(p);
        self
    }
    /// The solver (after the first geometry update).
    pub fn solver(&self) -> Option<&LubricationSolver> {
        self.solver.as_ref()
    }
    /// Station apertures of the last geometry (m).
    pub fn apertures(&self) -> &[f64] {
        &self.apertures
    }
    /// Station compliances of the last geometry (m²/Pa per unit depth; empty when none was
    /// passed to the fluid).
    pub fn compliance(&self) -> &[f64] {
        &self.compliance
    }
    /// Per station, 1/m₊ + 1/m₋ (1/kg per unit depth) of the faces of the last geometry, as the
    /// fluid's compliance used them (empty when the solid handed no masses).
    pub fn inverse_masses(&self) -> &[f64] {
        &self.inverse_masses
    }
}

/// The openings of the last geometry update as the solver reads them: at the stations, or at
/// the station cells' nodes.
fn geometry<'a>(station_cells: bool, apertures: &'a [f64], nodes: &'a [f64]) -> Geometry<'a> {
    if station_cells {
        Geometry::nodal(apertures, nodes)
    } else {
        Geometry::stations(apertures)
    }
}

impl FluidModel for LubricationFluid {
    type Error = LubricationAdapterError;

    fn stable_time_step(&self) -> f64 {
        self.max_step
    }

    fn update_geometry(&mut self, b: &SolidBoundary, step: &FluidStep) -> Result<(), Self::Error> {
        let ci = b
            .cracks
            .iter()
            .position(|c| c.well_station.is_some())
            .unwrap_or(0);
        let Some(c) = b.cracks.get(ci) else {
            return Err(LubricationAdapterError::Faces {
                crack: 0,
                reason: "no crack",
            });
        };
        let (u, l) = (&c.upper, &c.lower);
        let m = u.len();
        if l.len() != m || m < 2 || u.node_ids.len() != m || l.node_ids.len() != m {
            return Err(LubricationAdapterError::Faces {
                crack: ci,
                reason: "upper and lower faces must pair station by station (>= 2 stations, one id each)",
            });
        }
        let mid: Vec<[f64; 2]> = (0..m)
            .map(|k| {
                [
                    0.5 * (u.positions[k][0] + l.positions[k][0]),
                    0.5 * (u.positions[k][1] + l.positions[k][1]),
                ]
            })
            .collect();
        let mut s = vec![0.0; m];
        for k in 1..m {
            let d =
                ((mid[k][0] - mid[k - 1][0]).powi(2) + (mid[k][1] - mid[k - 1][1]).powi(2)).sqrt();
            s[k] = s[k - 1] + d;
        }
        // per station: the mid-line normal (openings and station-cell loads along it), the
        // tributary length, and whether both faces share the node (a crack tip)
        self.normals.clear();
        self.tributary.clear();
        self.shared.clear();
        self.apertures.clear();
        for k in 0..m {
            let n = left_normal(mid[k.saturating_sub(1)], mid[(k + 1).min(m - 1)])
                .unwrap_or([0.0, 1.0]);
            let g = [
                u.positions[k][0] - l.positions[k][0],
                u.positions[k][1] - l.positions[k][1],
            ];
            self.apertures.push(g[0] * n[0] + g[1] * n[1]);
            self.normals.push(n);
            let lo = if k > 0 { s[k] - s[k - 1] } else { 0.0 };
            let hi = if k + 1 < m { s[k + 1] - s[k] } else { 0.0 };
            self.tributary.push(0.5 * (lo + hi));
            self.shared.push(u.node_ids[k] == l.node_ids[k]);
        }
        self.compliance.clear();
        self.inverse_masses.clear();
        if u.inverse_masses.len() == m && l.inverse_masses.len() == m {
            self.inverse_masses
                .extend((0..m).map(|k| u.inverse_masses[k] + l.inverse_masses[k]));
        }
        if self.use_compliance && step.response_time2 > 0.0 && self.inverse_masses.len() == m {
            for k in 0..m {
                // a node shared by both faces (a crack tip) gets equal and opposite pressure
                // forces from the two faces: the opening there cannot respond
                let c = if self.shared[k] {
                    0.0
                } else {
                    step.response_time2 * self.inverse_masses[k] * self.tributary[k]
                };
                self.compliance.push(c);
            }
        }
        let well = match (self.half_model, c.well_station) {
            (true, Some(0)) | (true, None) => Well::SymmetryPlane,
            (true, Some(_)) => {
                return Err(LubricationAdapterError::Faces {
                    crack: ci,
                    reason: "half model: the well must be station 0",
                });
            }
            (false, Some(k)) if self.station_cells => Well::Cell(k),
            (false, Some(k)) => Well::Station(k),
            (false, None) => Well::None,
        };
        // the path's cell boundaries: the stations, or the segment midpoints (station cells)
        self.nodes.clone_from(&s);
        let s = if self.station_cells {
            let mut b = Vec::with_capacity(m + 1);
            b.push(s[0]);
            for k in 1..m {
                b.push(0.5 * (s[k - 1] + s[k]));
            }
            b.push(s[m - 1]);
            b
        } else {
            s
        };
        // a cell is identified by its upper or its lower face segment: when a tip node is
        // duplicated by an insertion, one of the two faces keeps both of its ids
        let keys: Vec<[(usize, usize); 2]> = if self.station_cells {
            (0..m)
                .map(|k| {
                    [
                        (u.node_ids[k], u.node_ids[k]),
                        (l.node_ids[k], l.node_ids[k]),
                    ]
                })
                .collect()
        } else {
            (0..m - 1)
                .map(|k| {
                    [
                        (u.node_ids[k], u.node_ids[k + 1]),
                        (l.node_ids[k], l.node_ids[k + 1]),
                    ]
                })
                .collect()
        };
        match self.solver.as_mut() {
            None => {
                let cfg = LubricationConfig {
                    front: self.front,
                    pressure_stabilisation: self.pressure_stabilisation,
                    stabilisation_kind: self.stabilisation_kind,
                    ..LubricationConfig::new(s, self.fluid, well)
                };
                let mut sv = LubricationSolver::new(cfg)?;
                if let Some(p) = self.pending_fill.take() {
                    sv.fill(
                        &geometry(self.station_cells, &self.apertures, &self.nodes),
                        p,
                    )?;
                }
                self.solver = Some(sv);
            }
            Some(sv) => {
                let carry: Vec<Option<usize>> = keys
                    .iter()
                    .map(|key| {
                        self.keys
                            .iter()
                            .position(|o| o[0] == key[0] || o[1] == key[1])
                    })
                    .collect();
                sv.regrid(s, well, &carry)?;
            }
        }
        self.keys = keys;
        self.crack = ci;
        Ok(())
    }

    fn advance(&mut self, dt: f64, rate: f64) -> Result<(), Self::Error> {
        let Some(sv) = self.solver.as_mut() else {
            return Err(LubricationAdapterError::Faces {
                crack: 0,
                reason: "advance before update_geometry",
            });
        };
        let g = geometry(self.station_cells, &self.apertures, &self.nodes);
        let g = if self.compliance.is_empty() {
            g
        } else {
            g.with_compliance(&self.compliance)
        };
        sv.step(dt, rate, &g)?;
        Ok(())
    }

    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, Self::Error> {
        let mut out = FaceLoads::zeros_like(b);
        let (Some(sv), Some(c)) = (self.solver.as_ref(), b.cracks.get(self.crack)) else {
            return Ok(out);
        };
        let p = sv.cell_pressures();
        let l = &mut out.cracks[self.crack];
        if self.station_cells {
            let m = c.upper.len();
            if p.len() != m || self.normals.len() != m || c.lower.len() != m {
                return Err(LubricationAdapterError::Faces {
                    crack: self.crack,
                    reason: "faces changed since the last geometry update",
                });
            }
            l.upper_nodal = vec![[0.0; 2]; m];
            l.lower_nodal = vec![[0.0; 2]; m];
            for (k, &pk) in p.iter().enumerate() {
                if self.shared[k] {
                    continue; // equal and opposite on one node: no net force
                }
                let f = pk * self.tributary[k];
                let n = self.normals[k];
                l.upper_nodal[k] = [f * n[0], f * n[1]];
                l.lower_nodal[k] = [-f * n[0], -f * n[1]];
            }
            return Ok(out);
        }
        if l.upper.len() != p.len() || l.lower.len() != p.len() {
            return Err(LubricationAdapterError::Faces {
                crack: self.crack,
                reason: "faces changed since the last geometry update",
            });
        }
        for (k, &pk) in p.iter().enumerate() {
            let nu = c.upper.segment_left_normal(k);
            let nl = c.lower.segment_left_normal(k);
            l.upper[k] = [pk * nu[0], pk * nu[1]];
            l.lower[k] = [-pk * nl[0], -pk * nl[1]];
        }
        Ok(out)
    }
}
