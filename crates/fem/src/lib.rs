//! # hydrofrac-fem — explicit dynamics on linear triangles with cohesive elements
//!
//! Plane-strain (or plane-stress) linear elasticity on constant-strain triangles (T3), row-sum
//! lumped mass, central-difference (velocity-Verlet) time integration, and 4-node cohesive
//! elements inserted extrinsically through `hydrofrac-topo` (node duplication by the TopS rule).
//!
//! ## The scheme
//! With lumped mass M, bulk force f_int = Σₑ Aₑ t Bₑᵀ(σ₀ + D Bₑ uₑ), cohesive force f_coh and
//! mass-proportional damping c:
//!
//! v_{n+½} = v_n + ½Δt (M⁻¹F_n − c v_n), u_{n+1} = u_n + Δt v_{n+½},
//! v_{n+1} = (v_{n+½} + ½Δt M⁻¹F_{n+1}) / (1 + ½cΔt), F = f_ext − f_int − f_coh.
//!
//! The step is stable for Δt ≤ 2/√λ_max(M⁻¹K); [`Model::stable_time_step`] estimates λ_max by
//! restarted Lanczos on the matrix-free operator (cohesive elements at their stiffness bound
//! [`CohesiveLaw::max_stiffness`]) and takes `safety × 2/√(θ + ‖r‖)`.
//!
//! Extrinsic insertion ([`Model::enable_extrinsic`]) checks every k steps the traction
//! t = σ̄ n of each fracturable facet (σ̄ = mean of the two neighbouring element stresses) against
//! the facet's strength ([`StrengthField`]); new elements start from
//! [`CohesiveLaw::insertion_state`] at that traction, new nodes copy their parent's u and v, and
//! masses are re-lumped (mass, momentum and kinetic energy unchanged).
//!
//! Loads: nodal forces, facet pressures on crack faces or the boundary
//! ([`Model::set_facet_pressure`] — how fluid pressure arrives), facet tractions, body
//! acceleration, initial (in-situ) stress; conditions: fixed/roller dofs, prescribed velocities,
//! absorbing (Lysmer) boundaries. [`Model::energies`] books kinetic, strain, cohesive, damping and
//! external work every step with the balance residual. [`Model::static_solve`] (faer sparse
//! Cholesky on the `sprs`-assembled K) gives the static reference state.
//!
//! Far field: a finite domain stands in for an infinite one when its boundary is far enough —
//! for a KGD scene use a domain ≥ 10× the final half-length with fixed or absorbing edges (the
//! Sneddon test's clamped plate 40a wide changes the centre opening by ≈ (a/R)² ≈ 0.25 %).
//!
//! ## Example: a bar under a tip load relaxes to the static solution
//! ```
//! use hydrofrac_fem::{BilinearLaw, Constraint, Dof, ElasticMaterial, Model};
//! use hydrofrac_topo::Mesh;
//! // 4 × 1 cells of 0.25 m, two triangles each
//! let mut coords = vec![];
//! for j in 0..2 { for i in 0..5 { coords.push([0.25 * i as f64, 0.25 * j as f64]); } }
//! let mut tris = vec![];
//! for i in 0..4 { tris.push([i, i + 1, i + 6]); tris.push([i, i + 6, i + 5]); }
//! let mesh = Mesh::from_triangles(coords, tris).unwrap();
//! let mat = ElasticMaterial::plane_strain(1e9, 0.25, 1000.0).unwrap();
//! let law = BilinearLaw::new(1e6, 1e6, 10.0, 0.05).unwrap(); // unused: no cohesive elements
//! let mut m = Model::new(mesh, mat, law).unwrap();
//! for n in [0, 5] {
//!     m.set_constraint(n, Dof::X, Constraint::Fixed).unwrap();
//!     m.set_constraint(n, Dof::Y, Constraint::Fixed).unwrap();
//! }
//! m.set_nodal_force(4, [1e3, 0.0]).unwrap();
//! m.set_nodal_force(9, [1e3, 0.0]).unwrap();
//! let u_static = m.static_solve().unwrap();
//! let report = m.relax(1e-8, 200_000).unwrap();
//! assert!(report.converged);
//! let rel = (m.displacement()[8] - u_static[8]).abs() / u_static[8].abs();
//! assert!(rel < 1e-6);
//! ```

#![warn(missing_docs)]
// Index loops over several parallel flat arrays read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

pub mod cohesive;
pub mod element;
mod error;
mod kernel;
mod material;
pub mod strength;
pub mod timestep;

pub use cohesive::{BilinearLaw, BilinearState, CohesiveLaw, CohesiveResponse};
pub use error::FemError;
pub use material::{ElasticMaterial, PlaneKind, plane_strain_modulus};
pub use strength::StrengthField;
mod model;
#[cfg(feature = "ppr")]
mod ppr_law;

pub use model::{
    Constraint, DEFAULT_MIN_ITEMS_PER_TASK, Dof, Energies, ExtrinsicOptions, InsertionCriterion,
    MassScaling, Model, RelaxReport, Side, TimeStepInfo,
};
pub use timestep::LambdaEstimate;
