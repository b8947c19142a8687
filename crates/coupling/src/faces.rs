//! Plain data exchanged between the solid and the fluid.

/// One crack face as a polyline of face nodes (ordered along the crack path).
///
/// Maps one-to-one onto a topo crack-face polyline: node ids, positions and velocities of the
/// cohesive elements' face nodes. Segment k joins nodes k and k+1.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FacePolyline {
    /// Solid node id of each station.
    pub node_ids: Vec<usize>,
    /// Positions (m).
    pub positions: Vec<[f64; 2]>,
    /// Velocities (m/s).
    pub velocities: Vec<[f64; 2]>,
    /// Inverse lumped mass of each node (1/kg per unit depth), when the solid is explicit with
    /// lumped masses; lets an implicit fluid anticipate the solid's response (empty if unknown).
    pub inverse_masses: Vec<f64>,
}

impl FacePolyline {
    /// Number of stations (nodes).
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    /// Whether the polyline has no nodes.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    /// Length of segment k (m).
    pub fn segment_length(&self, k: usize) -> f64 {
        let (a, b) = (self.positions[k], self.positions[k + 1]);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }
    /// Left unit normal of segment k (rotate the direction node k → k+1 by +90°; zero for a
    /// zero-length segment).
    pub fn segment_left_normal(&self, k: usize) -> [f64; 2] {
        left_normal(self.positions[k], self.positions[k + 1]).unwrap_or([0.0, 0.0])
    }
}

/// Left unit normal of the direction a → b (rotated by +90°); `None` when a = b.
pub(crate) fn left_normal(a: [f64; 2], b: [f64; 2]) -> Option<[f64; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = (dx * dx + dy * dy).sqrt();
    (l > 0.0).then(|| [-dy / l, dx / l])
}

/// The two faces of one crack with paired stations: station k of `upper` faces station k of
/// `lower` (they coincide, or share a node id, where the crack is closed, e.g. at the tips).
/// "Upper" is the face on the left of the path direction (increasing station index).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrackFaces {
    /// Face on the left of the path.
    pub upper: FacePolyline,
    /// Face on the right of the path.
    pub lower: FacePolyline,
    /// Station index of the well on this crack, if the well is on it.
    pub well_station: Option<usize>,
}

/// The injection well.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Well {
    /// Position (m).
    pub position: [f64; 2],
    /// Velocity (m/s).
    pub velocity: [f64; 2],
}

/// Everything the solid shows the fluid: its crack faces and the well, at one time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolidBoundary {
    /// Time of this state (s).
    pub time: f64,
    /// The cracks.
    pub cracks: Vec<CrackFaces>,
    /// The well.
    pub well: Well,
}

impl SolidBoundary {
    /// Whether `other` has the same cracks, node ids and station counts (so the two can be
    /// interpolated).
    pub fn same_shape(&self, other: &Self) -> bool {
        self.cracks.len() == other.cracks.len()
            && self.cracks.iter().zip(&other.cracks).all(|(a, b)| {
                a.upper.node_ids == b.upper.node_ids
                    && a.lower.node_ids == b.lower.node_ids
                    && a.upper.len() == b.upper.len()
                    && a.lower.len() == b.lower.len()
            })
    }

    /// Linear interpolation at θ ∈ [0, 1] between `self` (θ = 0) and `end` (θ = 1), of the same
    /// shape. Velocities become the chord velocity (x_end − x_start)/(t_end − t_start), which is
    /// consistent with the interpolated positions (the swept volume is exact).
    pub fn interpolate(&self, end: &Self, theta: f64) -> Self {
        let dt = end.time - self.time;
        let lerp =
            |a: [f64; 2], b: [f64; 2]| [a[0] + theta * (b[0] - a[0]), a[1] + theta * (b[1] - a[1])];
        let chord = |a: [f64; 2], b: [f64; 2], va: [f64; 2]| {
            if dt > 0.0 {
                [(b[0] - a[0]) / dt, (b[1] - a[1]) / dt]
            } else {
                va
            }
        };
        let face = |a: &FacePolyline, b: &FacePolyline| FacePolyline {
            node_ids: b.node_ids.clone(),
            positions: a
                .positions
                .iter()
                .zip(&b.positions)
                .map(|(x, y)| lerp(*x, *y))
                .collect(),
            velocities: (0..a.len())
                .map(|k| chord(a.positions[k], b.positions[k], a.velocities[k]))
                .collect(),
            inverse_masses: b.inverse_masses.clone(),
        };
        Self {
            time: self.time + theta * dt,
            cracks: self
                .cracks
                .iter()
                .zip(&end.cracks)
                .map(|(a, b)| CrackFaces {
                    upper: face(&a.upper, &b.upper),
                    lower: face(&a.lower, &b.lower),
                    well_station: b.well_station,
                })
                .collect(),
            well: Well {
                position: lerp(self.well.position, end.well.position),
                velocity: chord(self.well.position, end.well.position, self.well.velocity),
            },
        }
    }

    /// Linear extrapolation by `dt` with the current velocities (x + dt·v).
    pub fn extrapolate(&self, dt: f64) -> Self {
        let mut out = self.clone();
        out.time += dt;
        for c in &mut out.cracks {
            for f in [&mut c.upper, &mut c.lower] {
                for (x, v) in f.positions.iter_mut().zip(&f.velocities) {
                    x[0] += dt * v[0];
                    x[1] += dt * v[1];
                }
            }
        }
        out.well.position[0] += dt * out.well.velocity[0];
        out.well.position[1] += dt * out.well.velocity[1];
        out
    }
}

/// Tractions on the segments of one crack's faces (Pa), as force per unit face length and
/// depth, uniform along each segment, in global axes, acting **on the solid**.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrackLoads {
    /// One traction per segment of the upper face.
    pub upper: Vec<[f64; 2]>,
    /// One traction per segment of the lower face.
    pub lower: Vec<[f64; 2]>,
    /// Optional concentrated forces per unit depth (N/m, global axes) on the upper face's
    /// stations, one per station, added to the segment tractions (empty: none). A fluid whose
    /// pressure unknowns sit on the stations (dual cells) hands its load this way, lumped:
    /// p_k × (tributary length) along the station's normal.
    pub upper_nodal: Vec<[f64; 2]>,
    /// Optional concentrated forces per unit depth (N/m) on the lower face's stations.
    pub lower_nodal: Vec<[f64; 2]>,
}

/// Loads of the fluid on every crack.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaceLoads {
    /// One entry per crack of the [`SolidBoundary`] they were computed on.
    pub cracks: Vec<CrackLoads>,
}

impl FaceLoads {
    /// Zero loads shaped like `b`.
    pub fn zeros_like(b: &SolidBoundary) -> Self {
        Self {
            cracks: b
                .cracks
                .iter()
                .map(|c| CrackLoads {
                    upper: vec![[0.0; 2]; c.upper.len().saturating_sub(1)],
                    lower: vec![[0.0; 2]; c.lower.len().saturating_sub(1)],
                    upper_nodal: vec![],
                    lower_nodal: vec![],
                })
                .collect(),
        }
    }
    /// Whether the two have the same shape.
    pub fn same_shape(&self, o: &Self) -> bool {
        self.cracks.len() == o.cracks.len()
            && self.cracks.iter().zip(&o.cracks).all(|(a, b)| {
                a.upper.len() == b.upper.len()
                    && a.lower.len() == b.lower.len()
                    && a.upper_nodal.len() == b.upper_nodal.len()
                    && a.lower_nodal.len() == b.lower_nodal.len()
            })
    }
    /// self ← s·self.
    pub(crate) fn scale(&mut self, s: f64) {
        for a in &mut self.cracks {
            for x in a
                .upper
                .iter_mut()
                .chain(a.lower.iter_mut())
                .chain(a.upper_nodal.iter_mut())
                .chain(a.lower_nodal.iter_mut())
            {
                x[0] *= s;
                x[1] *= s;
            }
        }
    }
    /// self ← α·self + β·other (same shape).
    pub(crate) fn axpby(&mut self, alpha: f64, beta: f64, other: &Self) {
        for (a, b) in self.cracks.iter_mut().zip(&other.cracks) {
            for (x, y) in a
                .upper
                .iter_mut()
                .zip(&b.upper)
                .chain(a.lower.iter_mut().zip(&b.lower))
                .chain(a.upper_nodal.iter_mut().zip(&b.upper_nodal))
                .chain(a.lower_nodal.iter_mut().zip(&b.lower_nodal))
            {
                x[0] = alpha * x[0] + beta * y[0];
                x[1] = alpha * x[1] + beta * y[1];
            }
        }
    }
    /// Resultant force per unit depth (N/m) of the loads on `b`'s faces: Σ traction × segment length.
    pub fn resultant(&self, b: &SolidBoundary) -> [f64; 2] {
        let mut r = [0.0; 2];
        for (l, c) in self.cracks.iter().zip(&b.cracks) {
            for (t, f) in [(&l.upper, &c.upper), (&l.lower, &c.lower)] {
                for (k, tk) in t.iter().enumerate() {
                    let len = f.segment_length(k);
                    r[0] += tk[0] * len;
                    r[1] += tk[1] * len;
                }
            }
            for f in l.upper_nodal.iter().chain(&l.lower_nodal) {
                r[0] += f[0];
                r[1] += f[1];
            }
        }
        r
    }
}

/// How fluid pressures are passed to the solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureReference {
    /// The solid carries the in-situ stress σ0 as an initial stress: faces get the absolute
    /// fluid pressure.
    Absolute,
    /// The solid is stress-free at rest: faces get the net pressure p − σ0 (the fluid still works
    /// with absolute pressures, σ0 being its reference pressure).
    Net {
        /// In-situ confining stress normal to the crack (Pa, compression positive).
        sigma0: f64,
    },
}

impl PressureReference {
    /// Converts loads computed with absolute pressures into the solid's reference: for `Net`,
    /// removes σ0 acting normal to each face segment (+σ0 along the upper face's left normal,
    /// −σ0 along the lower face's left normal).
    pub fn to_solid(&self, loads: &mut FaceLoads, b: &SolidBoundary) {
        let PressureReference::Net { sigma0 } = *self else {
            return;
        };
        for (l, c) in loads.cracks.iter_mut().zip(&b.cracks) {
            for (k, t) in l.upper.iter_mut().enumerate() {
                let n = c.upper.segment_left_normal(k);
                t[0] -= sigma0 * n[0];
                t[1] -= sigma0 * n[1];
            }
            for (k, t) in l.lower.iter_mut().enumerate() {
                let n = c.lower.segment_left_normal(k);
                t[0] += sigma0 * n[0];
                t[1] += sigma0 * n[1];
            }
            // concentrated loads: the nodal equivalent of a uniform σ0 on the adjacent segments
            for (nodal, face, sign) in [
                (&mut l.upper_nodal, &c.upper, -1.0),
                (&mut l.lower_nodal, &c.lower, 1.0),
            ] {
                let m = face.len();
                if nodal.len() != m {
                    continue;
                }
                for j in 0..m.saturating_sub(1) {
                    let len = face.segment_length(j);
                    let n = face.segment_left_normal(j);
                    for k in [j, j + 1] {
                        nodal[k][0] += sign * sigma0 * 0.5 * len * n[0];
                        nodal[k][1] += sign * sigma0 * 0.5 * len * n[1];
                    }
                }
            }
        }
    }
}
