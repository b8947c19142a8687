//! Sub-grid closure for gaps too narrow for the lattice (the crack tip).
//!
//! See [`GapClosure`] for the model.

use crate::d2q9::{E, OPP, W};
use crate::error::LbmError;
use crate::lattice::{SolidOperator, SolidShare, collide_general};

/// Settings of the sub-grid gap closure (aperture thresholds in cells). Enable with
/// `Config::gap_closure = Some(GapClosure::default())`.
///
/// A slot resolved by one to three partially saturated cells is far more permeable than the
/// cubic law says (Q/Q_cl = 1.17 at 2 cells, 1.6 at 1 cell, 3.6 at half a cell on a taper at
/// τ = 0.8, `docs/validation/lbm.md`): the lattice cannot represent the parabola, so the wall
/// friction 12μq/w² per unit length that sets the cubic law is under-counted. The closure
/// adds the missing friction as a Darcy drag along the gap on the gap's fluid,
///
/// F_d = −k (u_x − v̄_x) e_x  in every active cell of the gap,
///
/// v̄ the mean velocity of its two walls, taken semi-implicitly in Guo's forcing
/// (u_x = (u*_x + k v̄_x/2)/(1 + k/2), stable for every k ≥ 0; the Guo source has zero mass,
/// so fluid is conserved exactly). Its reaction, the momentum it takes from the fluid,
/// k(u_x − v̄_x)(1 − ΣB ω_o/2) e_x (ΣB: the cell's PSM weight, ω_o the odd-moment rate; in a
/// partial cell part of the forcing is relaxed away by the solid operator), is booked half to each
/// wall ([`crate::ObjectForce::drag`]), so the momentum balance stays exact. The drag acts
/// along the gap only (gaps are vertical runs of cells, so along x): the cubic law concerns
/// the along-gap flux, and a drag on u_y would also act on the transverse acoustic modes of
/// the gap (with k < 0 that made a parabolic taper at τ = 0.6 unstable).
///
/// **Where.** A *gap* is a vertical run of active cells in one grid column bounded by fully
/// solid cells at both ends; its aperture is its fluid area per unit length,
/// w = Σ (1 − ε) over the run (for straight walls: the gap at the column centre).
///
/// **How much (calibration on uniform slots only).** k is chosen per gap so that the
/// *x-invariant* slot with that column's cross-section — the same ε and B per row, pressure
/// gradient G — carries the cubic-law flux Q = G w³/(12μ) (lubrication: each column behaves
/// as a uniform slot of its own aperture). That slot's steady state is solved exactly: its
/// x-odd populations (f_α − f_{Rα})/2 for the three directions with e_x = +1 obey a linear
/// system of 3n unknowns (n rows; u_y = 0 and δp uniform, the quadratic terms of the
/// equilibrium are even in e_x and drop out), assembled by applying the kernel's own
/// collision (`collide_general`, under the gap collision below) to unit vectors and solved densely. Q(k) falls
/// monotonically with k; k is found by a bracketed secant (Illinois) iteration to
/// |Q/Q_target − 1| < 1e-12 (in ln(1 + k) for k > 0).
///
/// **Gap collision.** By default ([`GapClosure::gap_trt_magic`] = `Some(3/16)`) the cells of
/// every closed gap collide with TRT, τ⁺ = τ (the viscosity is unchanged) and
/// τ⁻ = ½ + Λ/(τ − ½), whatever the lattice's own [`crate::Collision`]; the rest of the
/// lattice keeps it. The reason is the sign of the error the drag has to remove: with BGK
/// the half-way bounce-back wall sits at a τ-dependent place, too far into the fluid at
/// τ = 0.6, so one-cell gaps are too *tight* (a partial cell holding both faces of a slot:
/// Q/Q_cl = 0.57; a one-cell pure-fluid channel 0.08), and opening them needs an anti-drag
/// k < 0 beyond what is stable. With TRT and Λ = 3/16 the wall is mid-link at every τ, so
/// every under-resolved gap is too *permeable* (the same two gaps: 6.8 and 1.5 at τ = 0.6,
/// 6.7 and 1.5 at τ = 1) and a positive drag closes it. The column model below uses the same
/// per-cell collision, so the calibration stays exact. `None` keeps the lattice's collision
/// in the gaps (the closure of earlier versions; BGK at τ = 0.6 then leaves row-centred
/// one-cell gaps unclosed).
///
/// **Sign.** Under the gap collision the flux is over-predicted in sub-cell and 1–6 cell
/// gaps, so k > 0 there. Where it is *under*-predicted (possible near `off_above`, where the
/// target blends to the lattice's own flux, or with `gap_trt_magic = None` and BGK walls at
/// τ = 0.6, which sit ~0.1 cell too far in: −10 % at 3 cells) k < 0: the collision's own
/// wall friction is too large and the closure gives some back. A negative k must stay
/// within −¼ λ, λ = −ln ρ(M) the decay rate per step of the slowest x-invariant mode of the
/// gap without drag (λ capped at 1), so that mode keeps most of its damping; a gap that
/// would need more gets **no** drag (k = 0, its [`ClosedGap::flux_ratio`] shows the
/// remaining error); anti-drags at −½ λ made tapers diverge.
///
/// **Continuity.** Full matching below [`GapClosure::full_below`]; between it and
/// [`GapClosure::off_above`] the target flux blends linearly from the cubic law to the
/// lattice's own flux (its own collision, no drag), so a gap that widens past the threshold,
/// where its cells return to the lattice's collision, does not see a jump in flux (measured
/// on uniform slots: ≤ 0.1 % at w = 7.99). Wider gaps are left alone (the PSM wall offset of
/// ≤ 0.07 cell is then ≤ 3 % of the flux).
///
/// Calibrated for pressure-driven flow between resting walls; wall motion enters only through
/// v̄. The closure is recomputed for the columns whose cells [`crate::Lattice::update_object`]
/// touches and is deterministic (serial, fixed iterations).
///
/// ```
/// use hydrofrac_lbm::*;
/// // a 1.4-cell slot between two sub-cell walls: PSM alone is 2.4x too permeable at τ = 1
/// let (tau, g, a, w) = (1.0, 1e-6, 3.3, 1.4);
/// let nu = lattice_viscosity(tau).unwrap();
/// let mut cfg = Config::new(1, 8, tau);
/// cfg.pressure_drop_x = g;
/// cfg.gap_closure = Some(GapClosure::default());
/// let mut lat: Lattice = Lattice::new(cfg).unwrap();
/// lat.set_objects(vec![
///     SolidObject::rectangle(-1.0, -1.0, 2.0, a, [0.0; 2]).unwrap(),
///     SolidObject::rectangle(-1.0, a + w, 2.0, 9.0, [0.0; 2]).unwrap(),
/// ]).unwrap();
/// let gap = lat.closed_gaps()[0];
/// assert!(gap.open_flux_ratio > 1.5 && gap.drag > 0.0);
/// lat.run(3000).unwrap();
/// let q = lat.flux_through_column_face(0);
/// assert!((q / (g * w * w * w / (12.0 * nu)) - 1.0).abs() < 1e-6);
///
/// // half a cell inside one partial cell at τ = 0.6: BGK makes it too tight (0.57), the
/// // closure's TRT gap collision too permeable, and the drag closes it
/// let (tau, a, w) = (0.6, 3.25, 0.5);
/// let nu = lattice_viscosity(tau).unwrap();
/// let mut cfg = Config::new(1, 8, tau);
/// cfg.pressure_drop_x = g;
/// cfg.gap_closure = Some(GapClosure::default());
/// let mut lat: Lattice = Lattice::new(cfg).unwrap();
/// lat.set_objects(vec![
///     SolidObject::rectangle(-1.0, -1.0, 2.0, a, [0.0; 2]).unwrap(),
///     SolidObject::rectangle(-1.0, a + w, 2.0, 9.0, [0.0; 2]).unwrap(),
/// ]).unwrap();
/// let gap = lat.closed_gaps()[0];
/// assert!(gap.open_flux_ratio < 0.6 && gap.gap_open_flux_ratio > 6.0 && gap.drag > 0.0);
/// lat.run(3000).unwrap();
/// let q = lat.flux_through_column_face(0);
/// assert!((q / (g * w * w * w / (12.0 * nu)) - 1.0).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapClosure {
    /// Gaps with aperture w ≤ `full_below` are matched to the cubic law exactly (> 0).
    pub full_below: f64,
    /// Gaps with w ≥ `off_above` get no drag (≥ `full_below`); in between the target flux
    /// blends linearly from the cubic law to the lattice's own.
    pub off_above: f64,
    /// Collision in the cells of the closed gaps: `Some(Λ)` (default [`GAP_TRT_MAGIC`] = 3/16) runs them
    /// with TRT, τ⁺ = τ (same viscosity) and τ⁻ = ½ + Λ/(τ − ½), whatever the lattice's
    /// [`crate::Collision`]; `None` keeps the lattice's own collision there. See
    /// "Gap collision" above for why (BGK gaps at τ = 0.6 are too tight to be closed).
    pub gap_trt_magic: Option<f64>,
}

/// Default magic parameter of the gap collision: Λ = 3/16 puts half-way bounce-back walls
/// mid-link for Poiseuille flow at every τ.
pub const GAP_TRT_MAGIC: f64 = 3.0 / 16.0;

impl Default for GapClosure {
    /// Full matching below 6 cells, off above 8, TRT with Λ = 3/16 in the gaps.
    fn default() -> Self {
        GapClosure {
            full_below: 6.0,
            off_above: 8.0,
            gap_trt_magic: Some(GAP_TRT_MAGIC),
        }
    }
}

impl GapClosure {
    /// A closure with the given thresholds and the default gap collision (TRT, Λ = 3/16);
    /// errors unless 0 < `full_below` ≤ `off_above` < ∞.
    pub fn new(full_below: f64, off_above: f64) -> Result<Self, LbmError> {
        let g = GapClosure {
            full_below,
            off_above,
            ..GapClosure::default()
        };
        g.validate()?;
        Ok(g)
    }

    /// The same closure with the gap collision `magic` (`Some(Λ)`: TRT with magic Λ > 0 in
    /// the gaps; `None`: the lattice's own collision); errors unless Λ is finite and > 0.
    pub fn with_gap_trt_magic(self, magic: Option<f64>) -> Result<Self, LbmError> {
        let g = GapClosure {
            gap_trt_magic: magic,
            ..self
        };
        g.validate()?;
        Ok(g)
    }

    pub(crate) fn validate(&self) -> Result<(), LbmError> {
        if !(self.full_below.is_finite() && self.full_below > 0.0) {
            return Err(LbmError::InvalidParameter {
                name: "gap_closure.full_below",
                value: self.full_below,
                reason: "must be finite and > 0",
            });
        }
        if !(self.off_above.is_finite() && self.off_above >= self.full_below) {
            return Err(LbmError::InvalidParameter {
                name: "gap_closure.off_above",
                value: self.off_above,
                reason: "must be finite and >= full_below",
            });
        }
        if let Some(m) = self.gap_trt_magic
            && !(m.is_finite() && m > 0.0)
        {
            return Err(LbmError::InvalidParameter {
                name: "gap_closure.gap_trt_magic",
                value: m,
                reason: "TRT magic parameter must be finite and > 0",
            });
        }
        Ok(())
    }

    /// Blend factor r(w): 1 (cubic law) for w ≤ full_below, 0 for w ≥ off_above.
    fn blend(&self, w: f64) -> f64 {
        if w <= self.full_below {
            1.0
        } else if w >= self.off_above {
            0.0
        } else {
            (self.off_above - w) / (self.off_above - self.full_below)
        }
    }
}

/// One gap seen by the closure (see [`crate::Lattice::closed_gaps`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedGap {
    /// Grid column.
    pub x: usize,
    /// First active row of the gap.
    pub y0: usize,
    /// One past its last active row.
    pub y1: usize,
    /// Aperture w = Σ (1 − ε) over the gap's cells (cells).
    pub aperture: f64,
    /// Drag coefficient k applied to each of its cells (0: none; the cells still take the gap
    /// collision).
    pub drag: f64,
    /// Flux of the x-invariant slot of this cross-section without the closure (the lattice's
    /// own collision, no drag), over the cubic law.
    pub open_flux_ratio: f64,
    /// The same under the gap collision ([`GapClosure::gap_trt_magic`]) without drag (equal
    /// to `open_flux_ratio` where the gap keeps the lattice's collision).
    pub gap_open_flux_ratio: f64,
    /// The same with the gap collision and the drag k: what the gap's cells carry (1 to
    /// 1e-12 below `full_below` where a drag within its bounds reaches the cubic law).
    pub flux_ratio: f64,
}

/// One row of a gap: total solid fraction and its shares (velocities ignored).
pub(crate) struct ColumnRow {
    pub(crate) eps: f64,
    pub(crate) shares: Vec<SolidShare>,
}

/// The collision parameters the column model shares with the kernel.
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct Params {
    pub(crate) omega: f64,
    pub(crate) omega_m: f64,
    pub(crate) trt: bool,
    pub(crate) op: SolidOperator,
}

/// Steady x-invariant slot of one column's cross-section (x-odd populations only).
struct ColumnModel<'a> {
    rows: &'a [ColumnRow],
    p: Params,
}

/// Directions with e_x = +1 and their mirror images R (e_x → −e_x).
const POS: [usize; 3] = [1, 5, 8];
const MIR: [usize; 3] = [3, 6, 7];

impl ColumnModel<'_> {
    fn n(&self) -> usize {
        3 * self.rows.len()
    }

    /// Post-collision population α of row i from the odd representation c.
    fn fbar(c: &[f64], i: usize, a: usize) -> f64 {
        for m in 0..3 {
            if a == POS[m] {
                return c[3 * i + m];
            }
            if a == MIR[m] {
                return -c[3 * i + m];
            }
        }
        0.0
    }

    /// One stream + collide of the column: c → out, pressure gradient g, drag k.
    fn apply(&self, c: &[f64], g: f64, k: f64, out: &mut [f64]) {
        let n = self.rows.len() as i64;
        let drag = (k != 0.0).then_some((k, [0.0; 2]));
        let mut pf = vec![[0.0; 2]; 4];
        for (i, row) in self.rows.iter().enumerate() {
            let mut q = [0.0; 9];
            for a in 0..9 {
                let src = i as i64 - E[a][1] as i64;
                q[a] = if (0..n).contains(&src) {
                    // streamed from the row below/above; the linear pressure p = −G x adds
                    // G e_x w_α (the seam jump of a one-column periodic slot)
                    Self::fbar(c, src as usize, a) + g * E[a][0] as f64 * W[a]
                } else {
                    // half-way bounce-back from the solid cell beyond the gap
                    Self::fbar(c, i, OPP[a])
                };
            }
            if pf.len() < row.shares.len() {
                pf.resize(row.shares.len(), [0.0; 2]);
            }
            let (post, _, _) = collide_general(
                &q,
                row.eps,
                &row.shares,
                [0.0; 2],
                false,
                drag,
                self.p.omega,
                self.p.omega_m,
                self.p.trt,
                self.p.op,
                &mut pf[..row.shares.len()],
            );
            for m in 0..3 {
                out[3 * i + m] = 0.5 * (post[POS[m]] - post[MIR[m]]);
            }
        }
    }

    /// The homogeneous odd map M (row-major, M c = apply(c, 0, k)).
    fn matrix(&self, k: f64) -> Vec<f64> {
        let n = self.n();
        let mut m = vec![0.0; n * n];
        let mut e = vec![0.0; n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            e[j] = 1.0;
            self.apply(&e, 0.0, k, &mut col);
            e[j] = 0.0;
            for i in 0..n {
                m[i * n + j] = col[i];
            }
        }
        m
    }

    /// Steady volume flux through a column face per unit pressure gradient, with drag k.
    fn flux(&self, k: f64) -> f64 {
        let n = self.n();
        // (I − M) c = s, s = apply(0, 1, k)
        let mut a = self.matrix(k);
        for i in 0..n {
            for j in 0..n {
                let v = a[i * n + j];
                a[i * n + j] = if i == j { 1.0 } else { 0.0 } - v;
            }
        }
        let mut b = vec![0.0; n];
        self.apply(&vec![0.0; n], 1.0, k, &mut b);
        let c = solve_dense(&mut a, &mut b, n);
        // face flux: populations crossing eastwards arrive with f̄_α + w_α G, those crossing
        // westwards leave with f̄_{Rα} = −c: the pair (α, Rα) carries 2c + w_α G (times 3)
        let rows = self.rows.len();
        let mut q = 0.0;
        for i in 0..rows {
            for (m, &a) in POS.iter().enumerate() {
                let t = i as i64 + E[a][1] as i64;
                if t >= 0 && (t as usize) < rows {
                    q += 2.0 * c[3 * i + m] + W[a];
                }
            }
        }
        3.0 * q
    }

    /// Decay rate per step, −ln ρ(M), of the slowest x-invariant mode without drag
    /// (power iteration from a fixed start vector: deterministic).
    fn slowest_decay(&self) -> f64 {
        let n = self.n();
        let m = self.matrix(0.0);
        let mut v: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut w = vec![0.0; n];
        let (mut log_growth, steps, skip) = (0.0, 600, 200);
        for it in 0..steps {
            for i in 0..n {
                w[i] = (0..n).map(|j| m[i * n + j] * v[j]).sum();
            }
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                return f64::INFINITY;
            }
            if it >= skip {
                log_growth += norm.ln();
            }
            for i in 0..n {
                v[i] = w[i] / norm;
            }
        }
        -log_growth / (steps - skip) as f64
    }
}

/// Solves A x = b in place (Gaussian elimination with partial pivoting, row-major A).
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Vec<f64> {
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        let d = a[k * n + k];
        if d == 0.0 {
            continue;
        }
        for i in k + 1..n {
            let f = a[i * n + k] / d;
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k * n + j] * x[j];
        }
        let d = a[k * n + k];
        x[k] = if d == 0.0 { 0.0 } else { s / d };
    }
    x
}

/// Largest anti-drag, as a fraction of the slowest x-invariant decay rate λ of the gap.
const ANTI_DRAG: f64 = 0.25;

/// Largest drag tried (the flux of a gap of 1e-4 cell needs ~1e8).
const K_MAX: f64 = 1e14;

/// Calibrates the drag of a gap with rows `rows` and aperture `w` = Σ (1 − ε) over them,
/// the lattice's collision `p`, the gap's collision `pg`: returns (k, Q_p(0)/Q_cl,
/// Q_pg(0)/Q_cl, Q_pg(k)/Q_cl). The blend target between `full_below` and `off_above` is
/// taken towards the lattice's own flux Q_p(0), which the column has once it leaves the
/// closure, so the flux stays continuous when the collision switches back.
pub(crate) fn calibrate(
    rows: &[ColumnRow],
    w: f64,
    p: Params,
    pg: Params,
    nu: f64,
    cl: &GapClosure,
) -> (f64, f64, f64, f64) {
    let native = ColumnModel { rows, p };
    let model = ColumnModel { rows, p: pg };
    let qcl = w * w * w / (12.0 * nu);
    let q_native = native.flux(0.0);
    let q0 = if pg == p { q_native } else { model.flux(0.0) };
    let r = cl.blend(w);
    let target = qcl + (1.0 - r) * (q_native - qcl);
    let k = drag_coefficient(&model, q0, target, nu, w);
    let q = if k == 0.0 { q0 } else { model.flux(k) };
    (k, q_native / qcl, q0 / qcl, q / qcl)
}

/// Drag coefficient k that brings the flux Q(0) = `q0` of the gap to `target` (0: none).
///
/// Q(k) decreases with k. Where the lattice over-predicts (Q(0) > target) k > 0 is found in
/// t = ln(1 + k); where it under-predicts, a negative k (anti-drag: the lattice's own wall
/// friction is too large) is allowed down to −¼ λ, λ = −ln ρ(M) the decay rate per step of
/// the slowest x-invariant mode without drag; if the target needs more, k = 0.
fn drag_coefficient(model: &ColumnModel<'_>, q0: f64, target: f64, nu: f64, w: f64) -> f64 {
    if !(target > 0.0 && q0 > 0.0) || q0 == target {
        return 0.0;
    }
    if q0 < target {
        let k_min = -ANTI_DRAG * model.slowest_decay().min(1.0);
        let q_min = model.flux(k_min);
        if q_min <= target {
            // out of reach within the stability bound: no anti-drag at all
            return 0.0;
        }
        // bracket [k_min, 0]: Q(k_min) > target > Q(0); regula falsi (Illinois) in k
        return illinois(
            |k| (model.flux(k) / target).ln(),
            (k_min, (q_min / target).ln()),
            (0.0, (q0 / target).ln()),
        );
    }
    // h(t) = ln(Q(k)/target), t = ln(1 + k): h(0) > 0, decreasing
    let h = |t: f64| -> f64 {
        let q = model.flux(t.exp_m1());
        if q > 0.0 {
            (q / target).ln()
        } else {
            f64::NEG_INFINITY
        }
    };
    let (mut t0, mut h0) = (0.0, (q0 / target).ln());
    // first guess: Hele-Shaw friction 12ν/w² on the whole gap, then ×4 until bracketed
    let mut t1 = (12.0 * nu / (w * w)).ln_1p();
    let mut h1 = h(t1);
    while h1 > 0.0 {
        (t0, h0) = (t1, h1);
        t1 += 4f64.ln();
        if t1 > K_MAX.ln() {
            return t0.exp_m1();
        }
        h1 = h(t1);
    }
    illinois(h, (t0, h0), (t1, h1)).exp_m1()
}

/// Root of a decreasing h on a bracket (a, h(a) > 0), (b, h(b) < 0): Illinois regula falsi,
/// bisection where the secant is unusable; |h| < 1e-13 or a vanishing bracket.
fn illinois(h: impl Fn(f64) -> f64, lo: (f64, f64), hi: (f64, f64)) -> f64 {
    let ((mut t0, mut h0), (mut t1, mut h1)) = (lo, hi);
    let mut side = 0i8;
    let mut t = t1;
    for _ in 0..200 {
        t = if h1.is_finite() && h0 != h1 {
            (t0 * h1 - t1 * h0) / (h1 - h0)
        } else {
            0.5 * (t0 + t1)
        };
        if !(t > t0.min(t1) && t < t0.max(t1)) {
            t = 0.5 * (t0 + t1);
        }
        let ht = h(t);
        if ht.abs() < 1e-13 || (t1 - t0).abs() < 1e-15 * t.abs().max(1.0) {
            break;
        }
        if ht > 0.0 {
            (t0, h0) = (t, ht);
            if side == 1 {
                h1 *= 0.5;
            }
            side = 1;
        } else {
            (t1, h1) = (t, ht);
            if side == -1 {
                h0 *= 0.5;
            }
            side = -1;
        }
    }
    t
}
