//! Linear isotropic elasticity in plane strain or plane stress.

use crate::error::{FemError, positive};

/// The 2-D reduction of 3-D isotropic elasticity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneKind {
    /// ε_zz = 0 (thick body; the hydraulic-fracture default).
    Strain,
    /// σ_zz = 0 (thin plate).
    Stress,
}

/// A validated linear elastic isotropic material.
///
/// Stresses are σ = D ε with Voigt order (xx, yy, xy) and engineering shear strain γ_xy:
/// plane strain D = [[λ+2μ, λ, 0], [λ, λ+2μ, 0], [0, 0, μ]];
/// plane stress D = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticMaterial {
    young: f64,
    poisson: f64,
    density: f64,
    thickness: f64,
    kind: PlaneKind,
}

impl ElasticMaterial {
    /// A plane-strain material of unit thickness: Young's modulus E (Pa), Poisson ratio ν,
    /// density ρ (kg/m³).
    ///
    /// Errors: E or ρ not finite and > 0, ν outside (−1, 0.5).
    pub fn plane_strain(young: f64, poisson: f64, density: f64) -> Result<Self, FemError> {
        Self::new(young, poisson, density, 1.0, PlaneKind::Strain)
    }

    /// A plane-stress plate of the given thickness (m).
    pub fn plane_stress(
        young: f64,
        poisson: f64,
        density: f64,
        thickness: f64,
    ) -> Result<Self, FemError> {
        Self::new(young, poisson, density, thickness, PlaneKind::Stress)
    }

    /// General constructor; every argument is validated.
    pub fn new(
        young: f64,
        poisson: f64,
        density: f64,
        thickness: f64,
        kind: PlaneKind,
    ) -> Result<Self, FemError> {
        positive("young", young)?;
        if !(poisson > -1.0 && poisson < 0.5) {
            return Err(FemError::PoissonRatio { value: poisson });
        }
        positive("density", density)?;
        positive("thickness", thickness)?;
        Ok(Self {
            young,
            poisson,
            density,
            thickness,
            kind,
        })
    }

    /// Young's modulus E (Pa).
    pub fn young(&self) -> f64 {
        self.young
    }
    /// Poisson ratio ν.
    pub fn poisson(&self) -> f64 {
        self.poisson
    }
    /// Density ρ (kg/m³).
    pub fn density(&self) -> f64 {
        self.density
    }
    /// Out-of-plane thickness t (m); 1 in plane strain.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }
    /// Plane strain or plane stress.
    pub fn kind(&self) -> PlaneKind {
        self.kind
    }
    /// Shear modulus μ = E / (2(1+ν)) (Pa).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }
    /// The in-plane constants (D11, D12, D33) of the 3×3 elasticity matrix (Pa).
    pub fn d_constants(&self) -> (f64, f64, f64) {
        let (e, nu) = (self.young, self.poisson);
        match self.kind {
            PlaneKind::Strain => {
                let lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
                let mu = self.shear_modulus();
                (lam + 2.0 * mu, lam, mu)
            }
            PlaneKind::Stress => {
                let c = e / (1.0 - nu * nu);
                (c, c * nu, self.shear_modulus())
            }
        }
    }
    /// The modulus of the crack-opening formulas, E′ = E/(1−ν²) in plane strain, E in plane stress.
    pub fn crack_modulus(&self) -> f64 {
        match self.kind {
            PlaneKind::Strain => self.young / (1.0 - self.poisson * self.poisson),
            PlaneKind::Stress => self.young,
        }
    }
    /// Speed of in-plane dilatational (P) waves √(D11/ρ) (m/s); plane strain:
    /// c_p = √(E(1−ν)/(ρ(1+ν)(1−2ν))).
    pub fn p_wave_speed(&self) -> f64 {
        (self.d_constants().0 / self.density).sqrt()
    }
    /// Speed of shear waves √(μ/ρ) (m/s).
    pub fn s_wave_speed(&self) -> f64 {
        (self.shear_modulus() / self.density).sqrt()
    }
}

/// Plane-strain modulus E′ = E / (1 − ν²) (Pa).
///
/// ```
/// let e = hydrofrac_fem::plane_strain_modulus(5e9, 0.2).unwrap();
/// assert!((e - 5e9 / 0.96).abs() < 1e-3);
/// ```
pub fn plane_strain_modulus(young: f64, poisson: f64) -> Result<f64, FemError> {
    if !(poisson > -1.0 && poisson < 0.5) {
        return Err(FemError::PoissonRatio { value: poisson });
    }
    Ok(young / (1.0 - poisson * poisson))
}
