//! Nitrate movement with water flow; leaching out of the profile bottom.
//!
//! DSSAT-CSM `Soil/Inorganic_N/NFLUX.for` (CERES): a layer loses the share of its solute that is
//! in the water leaving it, `N * flow / (SW * DLAYR + flow)` (cm of water), for
//! - the saturated downward flux (drainage), where the layer first receives what came from the
//!   layer above on the same day, so a big rain can carry N through several layers;
//! - the unsaturated flow between layers (upward flow from evaporation, or downward).
//!
//! The outflow of a layer is limited to what it holds after today's other losses. What leaves
//! the bottom layer downward is leached. Like DSSAT, the upward unsaturated flow between layers
//! l and l+1 moves solute out of layer l into layer l-1 (NFLUX indexes UPFLOW by the layer it
//! takes N from); there is no upward solute flow out of the top layer.
//!
//! No anion adsorption (ADCOEF 0 for the soils used here), so all nitrate is in solution.

use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Move a solute (nitrate or urea) with today's water flows.
///
/// - `amount_kg_ha`: solute per layer at the start of the day;
/// - `delta_kg_ha`: today's change so far from other processes; the transport is added to it;
/// - `sw`: volumetric water at the start of the day;
/// - `flux_down_mm[l]`: water leaving layer l downward (saturated flow), mm;
/// - `flux_up_mm[l]`: unsaturated flow between layer l and l+1, mm, positive upward.
///
/// Returns the solute leached out of the bottom of the profile, kg/ha.
pub fn move_with_water(
    layers: &SoilLayers,
    amount_kg_ha: &[f64; MAX_LAYERS],
    delta_kg_ha: &mut [f64; MAX_LAYERS],
    sw: &[f64; MAX_LAYERS],
    flux_down_mm: &[f64; MAX_LAYERS],
    flux_up_mm: &[f64; MAX_LAYERS],
) -> f64 {
    let n = layers.n.min(MAX_LAYERS);
    if n == 0 {
        return 0.0;
    }
    let mut down = [0.0; MAX_LAYERS];
    let mut up = [0.0; MAX_LAYERS];
    let mut down_sat_above = 0.0;
    for l in 0..n {
        let water_cm = sw[l] * layers.thickness_cm[l];
        let own = amount_kg_ha[l].max(0.0);
        // Saturated downward flow, with what arrived from above today.
        let drain_cm = flux_down_mm[l].max(0.0) / 10.0;
        let carried = (own + if l > 0 { down_sat_above } else { 0.0 }).max(0.0);
        // (Without drainage the share is 0: skipping the division keeps this layer-to-layer
        // chain short on the many days without drainage.)
        let down_sat = if drain_cm != 0.0 && water_cm + drain_cm > 0.001 {
            carried * drain_cm / (water_cm + drain_cm)
        } else {
            0.0
        };
        down_sat_above = down_sat;
        // Unsaturated flow between l and l+1 (DSSAT UPFLOW(L)).
        let flow_cm = flux_up_mm[l] / 10.0;
        let mut down_unsat = 0.0;
        if flow_cm < 0.0 {
            down_unsat = own * flow_cm.abs() / (water_cm + flow_cm.abs());
        } else if flow_cm > 0.0 && l > 0 {
            up[l] = own * flow_cm / (water_cm + flow_cm);
        }
        down[l] = down_sat + down_unsat;
        // Limit the outflow to what the layer holds after today's losses.
        let available = (amount_kg_ha[l] + delta_kg_ha[l].min(0.0)).max(0.0);
        let out = down[l] + up[l];
        if out > available {
            let reduce = available / out;
            down[l] *= reduce;
            up[l] *= reduce;
        }
    }
    for l in 0..n {
        let from_above = if l > 0 { down[l - 1] } else { 0.0 };
        let from_below = if l + 1 < n { up[l + 1] } else { 0.0 };
        delta_kg_ha[l] += from_above + from_below - down[l] - up[l];
    }
    down[n - 1]
}
