//! [`CohesiveLaw`] for the PPR law of `hydrofrac-ppr` (feature `ppr`).

use hydrofrac_ppr::{PprLaw, PprState};

use crate::cohesive::{CohesiveLaw, CohesiveResponse};
use crate::error::FemError;

impl CohesiveLaw for PprLaw {
    type State = PprState;
    fn initial_state(&self) -> PprState {
        PprLaw::initial_state(self)
    }
    fn insertion_state(&self, t_n: f64, t_t: f64) -> PprState {
        self.state_at_insertion(t_n, t_t)
    }
    fn evaluate(&self, s: &PprState, dn: f64, dt: f64) -> CohesiveResponse<PprState> {
        let r = PprLaw::evaluate(self, s, dn, dt);
        CohesiveResponse {
            traction_n: r.traction_n,
            traction_t: r.traction_t,
            state: r.state,
            reversible_energy: r.reversible_energy,
        }
    }
    fn max_stiffness(&self) -> (f64, f64) {
        PprLaw::max_stiffness(self)
    }
    fn strengths(&self) -> (f64, f64) {
        let p = self.parameters();
        (p.sigma_max, p.tau_max)
    }
    fn with_strengths(&self, sigma_max: f64, tau_max: f64) -> Result<Self, FemError> {
        PprLaw::with_strengths(self, sigma_max, tau_max)
            .map_err(|e| FemError::CohesiveLaw(e.to_string()))
    }
    fn is_failed(&self, s: &PprState) -> bool {
        s.is_failed()
    }
    fn dissipated_energy(&self, s: &PprState) -> f64 {
        s.dissipated_energy()
    }
}
