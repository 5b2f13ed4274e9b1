//! Soil mineral N component: state, daily driver, mass accounting.
//!
//! One day follows DSSAT-CSM `SoilOrg` + `SoilNi` (CERES soil N, NSWIT 1, MESOM G): rates are
//! computed from the start-of-day state and summed into per-layer changes, then integrated:
//! 1. organic matter decomposition (net mineralization to NH4, or immobilization from NH4 then NO3);
//! 2. fertilizer applied today (placed by [`SoilNitrogen::apply_fertilizer`]);
//! 3. urea hydrolysis to NH4 (all urea left 21 days after an application hydrolyses at once);
//! 4. nitrification of the start-of-day NH4, less its N2O and NO emissions (DayCent);
//! 5. denitrification of the start-of-day NO3 (and the NO it releases from NH4);
//! 6. nitrate (and urea) transport with the water flows, leaching out of the bottom.
//!
//! Fertilizer left on the surface (FACD AP001 / AP003) also feeds the top layer's oxidised film
//! (DSSAT-CSM OXLAYER, [`crate::oxidation_layer`]), which runs between steps 2 and 3 from then
//! on and is where ammonia volatilises; incorporated or injected N never volatilises.
//!
//! Plant uptake ([`SoilNitrogen::uptake`], in `n_uptake.rs`) removes N immediately.

use crate::fertilizer;
use crate::fertilizer::Placement;
use crate::inputs::management::InitialLayer;
use crate::nitrate_transport::move_with_water;
use crate::nitrification::{
    nitrification_fraction_with, nitrification_gas_at_ratio_kg_ha, no_n2o_ratios, RainPulse,
};
use crate::organic_matter::{decay_water_factor, OrganicMatter};
use crate::oxidation_layer::{FilmDay, OxidationLayer, SurfaceDay, TopLayerN};
use crate::simulation::MAX_LAYERS;
use crate::soil_constants::SoilConstants;
use crate::soil_layers::SoilLayers;
use crate::soil_water::{initial_layer_values, WaterFluxes};
use crate::{denitrification, denitrification::DenitLayer};

/// Days after a urea application when all urea left is taken as hydrolysed (SoilNi IUOF).
const UREA_FULL_HYDROLYSIS_DAYS: u16 = 21;

/// Cumulative N flows since the start, kg N/ha.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NitrogenTotals {
    pub fertilizer_kg_ha: f64,
    /// Residue N added to the soil after the start (e.g. senesced roots).
    pub residue_added_kg_ha: f64,
    pub uptake_kg_ha: f64,
    pub leached_kg_ha: f64,
    pub denitrified_kg_ha: f64,
    /// N2O and NO emitted by nitrification, and NO from denitrification (taken from NH4).
    pub gaseous_kg_ha: f64,
    /// Ammonia volatilised from the surface film (DSSAT TOTAML).
    pub volatilized_kg_ha: f64,
    pub mineralized_net_kg_ha: f64,
    pub nitrified_kg_ha: f64,
    pub urea_hydrolyzed_kg_ha: f64,
}

/// Soil N state per computational layer (fixed arrays, plain `Clone`, no allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct SoilNitrogen {
    /// Nitrate N, kg N/ha.
    pub no3_kg_ha: [f64; MAX_LAYERS],
    /// Ammonium N, kg N/ha.
    pub nh4_kg_ha: [f64; MAX_LAYERS],
    /// Urea N, kg N/ha.
    pub urea_kg_ha: [f64; MAX_LAYERS],
    /// Fresh organic matter and humus.
    pub organic: OrganicMatter,
    /// Fertilizer applied but not yet taken into the layers by `daily`.
    pub pending: PendingFertilizer,
    /// Consecutive days each layer has been wetter than DUL (denitrification lag).
    pub wet_days: [u16; MAX_LAYERS],
    /// Wet days (water-filled pore space >= 0.8) counted for the N2:N2O ratio of denitrification.
    pub wet80_days: [u8; MAX_LAYERS],
    /// NO pulse after rain on dry soil.
    pub rain_pulse: RainPulse,
    /// Days since the last urea application (`None`: no urea pending).
    pub days_since_urea: Option<u16>,
    /// The top layer's oxidised film (active once fertilizer is left on the surface).
    pub film: OxidationLayer,
    /// [urea, NH4, NO3] left on the surface since the last `daily`, kg N/ha.
    film_pending: [f64; 3],
    /// Number of layers in use.
    pub n_layers: usize,
    /// Cumulative flows.
    pub totals: NitrogenTotals,
}

/// Most layers that can receive fertilizer between two `daily` calls (one per application
/// depth of the day; a further layer's N goes into its pools at once).
pub const MAX_PENDING_LAYERS: usize = 4;

/// Fertilizer N applied but not yet taken into the layers, kg N/ha: NO3, NH4 and urea of each
/// fertilized layer (a few layers instead of full `MAX_LAYERS` arrays: a smaller state).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PendingFertilizer {
    /// Layer index of each entry, in order of first application.
    layer: [u8; MAX_PENDING_LAYERS],
    /// [NO3, NH4, urea] of each entry.
    n_kg_ha: [[f64; 3]; MAX_PENDING_LAYERS],
    len: u8,
}

impl PendingFertilizer {
    /// [NO3, NH4, urea] pending in layer `l`, kg N/ha.
    pub fn layer_kg_ha(&self, l: usize) -> [f64; 3] {
        self.entries()
            .find(|&(layer, _)| layer == l)
            .map_or([0.0; 3], |(_, n)| n)
    }

    /// Whether nothing is pending.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// (layer, [NO3, NH4, urea]) per entry, in order of first application.
    fn entries(&self) -> impl Iterator<Item = (usize, [f64; 3])> + '_ {
        (0..usize::from(self.len)).map(|i| (usize::from(self.layer[i]), self.n_kg_ha[i]))
    }

    /// The entries ordered by layer, as the per-layer sums of `daily` and the totals visit
    /// them (so every sum is the one over full per-layer arrays: adding zeros changes nothing).
    fn by_layer(&self) -> ([(usize, [f64; 3]); MAX_PENDING_LAYERS], usize) {
        let mut out = [(0, [0.0; 3]); MAX_PENDING_LAYERS];
        let len = usize::from(self.len);
        for (i, e) in self.entries().enumerate() {
            out[i] = e;
        }
        out[..len].sort_unstable_by_key(|&(l, _)| l);
        (out, len)
    }

    /// Add [NO3, NH4, urea] to layer `l`; false when `l` would be a new entry and all are used.
    fn add(&mut self, l: usize, n: [f64; 3]) -> bool {
        let len = usize::from(self.len);
        let i = match self.layer[..len].iter().position(|&x| usize::from(x) == l) {
            Some(i) => i,
            None if len < MAX_PENDING_LAYERS => {
                self.layer[len] = l as u8;
                self.n_kg_ha[len] = [0.0; 3];
                self.len += 1;
                len
            }
            None => return false,
        };
        for (pending, add) in self.n_kg_ha[i].iter_mut().zip(n) {
            *pending += add;
        }
        true
    }

    /// `acc` plus, one by one, the entries of each form of `forms` (0 NO3, 1 NH4, 2 urea) in
    /// layer order: the running sum over full per-layer arrays, bit for bit.
    fn add_in_layer_order(&self, mut acc: f64, forms: &[usize]) -> f64 {
        let (entries, len) = self.by_layer();
        for &form in forms {
            for (_, n) in &entries[..len] {
                acc += n[form];
            }
        }
        acc
    }
}

/// N fluxes of one day, kg N/ha.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NitrogenDay {
    pub leached_kg_ha: f64,
    pub denitrified_kg_ha: f64,
    pub mineralized_net_kg_ha: f64,
    pub nitrified_kg_ha: f64,
    /// N2O and NO emitted by nitrification, and NO from denitrification (taken from NH4):
    /// a loss of the balance besides leaching and denitrification.
    pub gaseous_kg_ha: f64,
    /// Urea hydrolysed to NH4.
    pub urea_hydrolyzed_kg_ha: f64,
    /// Fertilizer N that entered the layers today.
    pub fertilizer_kg_ha: f64,
    /// Ammonia volatilised from the surface film.
    pub volatilized_kg_ha: f64,
}

/// Today's per-layer changes, kg N/ha.
#[derive(Debug, Clone, Copy)]
struct Deltas {
    no3: [f64; MAX_LAYERS],
    nh4: [f64; MAX_LAYERS],
    urea: [f64; MAX_LAYERS],
}

impl SoilNitrogen {
    /// Initial state: NO3/NH4 from the initial-condition table (ppm, mapped onto the layers by
    /// [`initial_layer_values`], depth-weighted like DSSAT), humus from organic C, and
    /// `root_residue_kg_ha` of root residue.
    pub fn new(
        layers: &SoilLayers,
        initial: &[InitialLayer],
        root_residue_kg_ha: f64,
    ) -> SoilNitrogen {
        let (_, nh4_ppm, no3_ppm) = initial_layer_values(layers, initial);
        let mut no3 = [0.0; MAX_LAYERS];
        let mut nh4 = [0.0; MAX_LAYERS];
        let mut mineral = [0.0; MAX_LAYERS];
        for l in 0..layers.n.min(MAX_LAYERS) {
            no3[l] = no3_ppm[l].max(0.0) * layers.kg_ha_per_ppm(l);
            nh4[l] = nh4_ppm[l].max(0.0) * layers.kg_ha_per_ppm(l);
            mineral[l] = no3[l] + nh4[l];
        }
        SoilNitrogen {
            no3_kg_ha: no3,
            nh4_kg_ha: nh4,
            urea_kg_ha: [0.0; MAX_LAYERS],
            organic: OrganicMatter::new(layers, root_residue_kg_ha, &mineral),
            pending: PendingFertilizer::default(),
            wet_days: [0; MAX_LAYERS],
            wet80_days: [0; MAX_LAYERS],
            rain_pulse: RainPulse::default(),
            days_since_urea: None,
            film: OxidationLayer::new(
                layers,
                TopLayerN {
                    urea: 0.0,
                    nh4: nh4[0],
                    no3: no3[0],
                },
            ),
            film_pending: [0.0; 3],
            n_layers: layers.n,
            totals: NitrogenTotals::default(),
        }
    }

    /// Apply `n_kg_ha` of fertilizer N of DSSAT material `material` (e.g. `FE004`) at
    /// `depth_cm`, in the layer containing that depth ([`Placement::AtDepth`]). It enters the soil
    /// in the next [`SoilNitrogen::daily`] call (same day, as in DSSAT, where fertilizer is added
    /// to the day's rates and does not nitrify that day). An unknown material is taken as
    /// ammonium; validate codes first with [`fertilizer::check_material`]. Non-positive amounts
    /// are ignored.
    pub fn apply_fertilizer(
        &mut self,
        layers: &SoilLayers,
        n_kg_ha: f64,
        material: &str,
        depth_cm: f64,
    ) {
        self.apply_fertilizer_placed(layers, n_kg_ha, material, depth_cm, Placement::AtDepth);
    }

    /// [`SoilNitrogen::apply_fertilizer`] by the application method's `placement` (DSSAT-CSM
    /// Fert_Place FertLayers / FertApply): on the surface it goes into the top layer and its
    /// oxidised film; incorporated, over the layers down to `depth_cm`; deep, into the layer at
    /// the depth but not the top one.
    pub fn apply_fertilizer_placed(
        &mut self,
        layers: &SoilLayers,
        n_kg_ha: f64,
        material: &str,
        depth_cm: f64,
        placement: Placement,
    ) {
        if n_kg_ha.is_nan() || n_kg_ha <= 0.0 {
            return;
        }
        let forms = fertilizer::n_forms(material).unwrap_or(fertilizer::NForms {
            no3_frac: 0.0,
            nh4_frac: 1.0,
            urea_frac: 0.0,
        });
        let n = [
            n_kg_ha * forms.no3_frac,
            n_kg_ha * forms.nh4_frac,
            n_kg_ha * forms.urea_frac,
        ];
        let (shares, len) = fertilizer::layer_shares(layers, depth_cm, placement);
        for &(l, share) in &shares[..len] {
            self.place(l, n.map(|x| x * share));
        }
        if placement == Placement::Surface {
            self.film_pending[0] += n[2];
            self.film_pending[1] += n[1];
            self.film_pending[2] += n[0];
            self.film.fertilize(fertilizer::type_number(material));
        }
        self.totals.fertilizer_kg_ha += n_kg_ha;
    }

    /// [NO3, NH4, urea] into layer `l` with the day's other fertilizer.
    fn place(&mut self, l: usize, n: [f64; 3]) {
        if !self.pending.add(l, n) {
            // More fertilized layers than MAX_PENDING_LAYERS before one `daily`: this one's N
            // enters its pools now (it then also takes part in today's transformations).
            self.no3_kg_ha[l] += n[0];
            self.nh4_kg_ha[l] += n[1];
            self.urea_kg_ha[l] += n[2];
            if n[2] > 1e-4 {
                self.days_since_urea = Some(0);
            }
        }
    }

    /// Add fresh residue (e.g. senesced roots) of `dry_matter_kg_ha` holding `n_kg_ha` to layer `l`,
    /// with the maize root composition. Counted as an N input of the balance.
    pub fn add_root_residue(&mut self, l: usize, dry_matter_kg_ha: f64, n_kg_ha: f64) {
        if l >= self.n_layers {
            return;
        }
        let n = n_kg_ha.max(0.0);
        self.organic.add_residue(
            l,
            dry_matter_kg_ha,
            n,
            crate::organic_matter::MAIZE_ROOT_FRACTIONS,
        );
        self.totals.residue_added_kg_ha += n;
    }

    /// One day of mineralization, nitrification, denitrification, urea hydrolysis and
    /// nitrate transport. DSSAT computes all soil N rates with the start-of-day water content
    /// `sw_before`. A surface film, if any, sees a sunless day without evaporation
    /// ([`SurfaceDay::without_weather`]); the engine gives it the day's weather through
    /// [`SoilNitrogen::daily_with`].
    pub fn daily(
        &mut self,
        layers: &SoilLayers,
        sw_before: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        fluxes: &WaterFluxes,
        flux_up_mm: &[f64; MAX_LAYERS],
    ) -> NitrogenDay {
        let consts = SoilConstants::new(layers);
        let ratios = self.no_n2o_ratios(layers, &consts, sw_before);
        self.daily_with(
            layers, &consts, sw_before, &ratios, st_c, fluxes, flux_up_mm, None,
        )
    }

    /// The NO:N2O ratio of nitrification of each layer at start-of-day water `sw_before`
    /// (DayCent; [`no_n2o_ratios`]), as [`SoilNitrogen::daily_with`] needs it.
    pub fn no_n2o_ratios(
        &self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw_before: &[f64; MAX_LAYERS],
    ) -> [f64; MAX_LAYERS] {
        let n = layers.n.min(self.n_layers).min(MAX_LAYERS);
        no_n2o_ratios(
            n,
            sw_before,
            &layers.dul,
            &consts.inter_por,
            &consts.inter_por_pow,
        )
    }

    /// [`SoilNitrogen::daily`] with the layers' precomputed constants (`consts` must be
    /// `SoilConstants::new(layers)`) and the day's NO:N2O ratios
    /// ([`SoilNitrogen::no_n2o_ratios`] of `sw_before`). The ratios are a long chain of
    /// divisions that depends only on the start-of-day water: the engine computes them first
    /// thing in the day, so that the CPU overlaps them with the water flows. `surface` is the
    /// day's surface conditions, read only while a surface film runs ([`SoilNitrogen::film`]
    /// `.active`: most seasons never leave fertilizer on the surface, and the engine builds it
    /// only then); `None` is a sunless day without evaporation, as [`SoilNitrogen::daily`].
    #[allow(clippy::too_many_arguments)]
    pub fn daily_with(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw_before: &[f64; MAX_LAYERS],
        ratios: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        fluxes: &WaterFluxes,
        flux_up_mm: &[f64; MAX_LAYERS],
        surface: Option<&SurfaceDay>,
    ) -> NitrogenDay {
        let n = layers.n.min(self.n_layers).min(MAX_LAYERS);
        let sw = sw_before;
        let mut day = NitrogenDay::default();
        let mut d = Deltas {
            no3: [0.0; MAX_LAYERS],
            nh4: [0.0; MAX_LAYERS],
            urea: [0.0; MAX_LAYERS],
        };

        // The day's rain (infiltration + runoff, less irrigation) drives DayCent's NO pulse
        // (DSSAT SOILNI calls nox_pulse with the weather's RAIN).
        let rain_pulse = self
            .rain_pulse
            .step(fluxes.infiltration_mm + fluxes.runoff_mm - fluxes.irrigation_mm);

        self.add_pending_fertilizer(n, &mut d, &mut day);
        // Nothing is left on the film before the first surface application activates it.
        if self.film.active {
            let surface = surface
                .copied()
                .unwrap_or_else(|| SurfaceDay::without_weather(st_c[0], sw[0]));
            self.surface_film(layers, &surface, &mut d, &mut day);
        }
        self.hydrolyse_urea(layers, sw, st_c, &mut d, &mut day);
        self.mineralize(layers, consts, sw, st_c, &mut d, &mut day);
        let mut no_n2o_ratios = [0.0; MAX_LAYERS];
        self.nitrify(
            layers,
            consts,
            sw,
            st_c,
            ratios,
            rain_pulse,
            &mut no_n2o_ratios,
            &mut d,
            &mut day,
        );
        self.denitrify(layers, consts, sw, st_c, &no_n2o_ratios, &mut d, &mut day);

        // Transport with water: urea while any is present, then nitrate.
        if self.days_since_urea.is_some() {
            let urea_leached = move_with_water(
                layers,
                &self.urea_kg_ha,
                &mut d.urea,
                sw,
                &fluxes.flux_down_mm,
                flux_up_mm,
            );
            day.leached_kg_ha += urea_leached;
        }
        day.leached_kg_ha += move_with_water(
            layers,
            &self.no3_kg_ha,
            &mut d.no3,
            sw,
            &fluxes.flux_down_mm,
            flux_up_mm,
        );

        for l in 0..n {
            self.no3_kg_ha[l] += d.no3[l];
            self.nh4_kg_ha[l] += d.nh4[l];
            self.urea_kg_ha[l] += d.urea[l];
        }
        self.totals.leached_kg_ha += day.leached_kg_ha;
        self.totals.denitrified_kg_ha += day.denitrified_kg_ha;
        self.totals.gaseous_kg_ha += day.gaseous_kg_ha;
        self.totals.mineralized_net_kg_ha += day.mineralized_net_kg_ha;
        self.totals.nitrified_kg_ha += day.nitrified_kg_ha;
        self.totals.urea_hydrolyzed_kg_ha += day.urea_hydrolyzed_kg_ha;
        self.totals.volatilized_kg_ha += day.volatilized_kg_ha;
        day
    }

    /// The oxidised film of the top layer (DSSAT-CSM OXLAYER, called by SOILNI after the day's
    /// fertilizer): its hydrolysis, volatilisation and nitrification replace the top layer's
    /// changes so far.
    fn surface_film(
        &mut self,
        layers: &SoilLayers,
        surface: &SurfaceDay,
        d: &mut Deltas,
        day: &mut NitrogenDay,
    ) {
        let added = std::mem::take(&mut self.film_pending);
        let top = TopLayerN {
            urea: self.urea_kg_ha[0] + d.urea[0],
            nh4: self.nh4_kg_ha[0] + d.nh4[0],
            no3: self.no3_kg_ha[0] + d.no3[0],
        };
        let mut film = FilmDay::default();
        let after = self.film.day(layers, surface, top, added, &mut film);
        d.urea[0] = after.urea - self.urea_kg_ha[0];
        d.nh4[0] = after.nh4 - self.nh4_kg_ha[0];
        d.no3[0] = after.no3 - self.no3_kg_ha[0];
        day.volatilized_kg_ha += film.volatilized_kg_ha;
        day.nitrified_kg_ha += film.nitrified_kg_ha;
        day.urea_hydrolyzed_kg_ha += film.urea_hydrolyzed_kg_ha;
    }

    fn add_pending_fertilizer(&mut self, n: usize, d: &mut Deltas, day: &mut NitrogenDay) {
        // Most days nothing is pending.
        if self.pending.is_empty() {
            return;
        }
        let mut urea_added = false;
        // In layer order, as over full per-layer arrays (the other layers would add zeros).
        let (entries, len) = self.pending.by_layer();
        for &(l, [no3, nh4, urea]) in entries[..len].iter().filter(|(l, _)| *l < n) {
            d.no3[l] += no3;
            d.nh4[l] += nh4;
            d.urea[l] += urea;
            day.fertilizer_kg_ha += no3 + nh4 + urea;
            urea_added |= urea > 1e-4;
        }
        self.pending = PendingFertilizer::default();
        if urea_added {
            self.days_since_urea = Some(0);
        }
    }

    /// Urea hydrolysis (SoilNi): rate AK from organic C and pH (at least 0.25/d), times the lower
    /// of the water factor (WFSOM + 0.2) and temperature factor (ST / 40 + 0.2).
    fn hydrolyse_urea(
        &mut self,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        d: &mut Deltas,
        day: &mut NitrogenDay,
    ) {
        let Some(days) = self.days_since_urea else {
            return;
        };
        let n = layers.n.min(self.n_layers).min(MAX_LAYERS);
        if days >= UREA_FULL_HYDROLYSIS_DAYS {
            // Everything applied 21 days ago has hydrolysed (SoilNi IUOF).
            for l in 0..n {
                let u = self.urea_kg_ha[l].max(0.0);
                d.urea[l] -= u;
                d.nh4[l] += u;
                day.urea_hydrolyzed_kg_ha += u;
            }
            self.days_since_urea = None;
            if d.urea[..n].iter().all(|&x| x <= 0.0) {
                return;
            }
        } else {
            self.days_since_urea = Some(days + 1);
        }
        for l in 0..n {
            let urea = self.urea_kg_ha[l] + d.urea[l];
            if urea <= 0.0 {
                continue;
            }
            let oc_pct = self.organic.humus_c_kg_ha[l] * 1e-4 / layers.kg_ha_per_ppm(l);
            let ph = layers.ph[l];
            let ak = (-1.12 + 1.31 * oc_pct + 0.203 * ph - 0.155 * oc_pct * ph).max(0.25);
            let water = (decay_water_factor(layers, l, sw[l]) + 0.2).clamp(0.0, 1.0);
            let temp = (st_c[l] / 40.0 + 0.2).clamp(0.0, 1.0);
            let hydrolysed = (ak * water.min(temp) * urea).min(urea);
            d.urea[l] -= hydrolysed;
            d.nh4[l] += hydrolysed;
            day.urea_hydrolyzed_kg_ha += hydrolysed;
        }
    }

    #[allow(clippy::needless_range_loop)] // parallel per-layer arrays
    /// Organic matter decomposition; net release goes to NH4, net immobilization comes from NH4
    /// then NO3, any shortfall passed on to the next layer (SoilNi).
    fn mineralize(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        d: &mut Deltas,
        day: &mut NitrogenDay,
    ) {
        let n = layers.n.min(self.n_layers).min(MAX_LAYERS);
        let mut mineral = [0.0; MAX_LAYERS];
        for l in 0..n {
            mineral[l] = self.no3_kg_ha[l] + self.nh4_kg_ha[l];
        }
        let mut net = [0.0; MAX_LAYERS];
        self.organic
            .decompose_with(layers, consts, sw, st_c, &mineral, &mut net);
        let mut shortfall = 0.0;
        for l in 0..n {
            let mut nnom = net[l] - shortfall;
            shortfall = 0.0;
            if nnom >= 0.0 {
                d.nh4[l] += nnom;
                day.mineralized_net_kg_ha += nnom;
                continue;
            }
            let nh4_avail = (self.nh4_kg_ha[l] + d.nh4[l]).max(0.0);
            let from_nh4 = (-nnom).min(nh4_avail);
            d.nh4[l] -= from_nh4;
            nnom += from_nh4;
            let no3_avail = (self.no3_kg_ha[l] + d.no3[l]).max(0.0);
            let from_no3 = (-nnom).min(no3_avail);
            d.no3[l] -= from_no3;
            nnom += from_no3;
            day.mineralized_net_kg_ha -= from_nh4 + from_no3;
            shortfall = -nnom;
        }
        if shortfall > 0.0 && n > 0 {
            // Immobilization no layer could supply goes back to the humus it was drawn for,
            // keeping the N balance exact (DSSAT leaves this case unbalanced; it is rare).
            self.organic.humus_n_kg_ha[n - 1] -= shortfall;
        }
    }

    /// Nitrification of the start-of-day ammonium, limited to what is left today; 0.1 % of it
    /// leaves as N2O and a diffusivity-dependent share as NO (`no_n2o_ratio` is kept per layer
    /// for the NO of denitrification).
    #[allow(clippy::too_many_arguments)]
    fn nitrify(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        ratios: &[f64; MAX_LAYERS],
        rain_pulse: f64,
        no_n2o_ratio_out: &mut [f64; MAX_LAYERS],
        d: &mut Deltas,
        day: &mut NitrogenDay,
    ) {
        let n = layers.n.min(self.n_layers).min(MAX_LAYERS);
        // The day's NO:N2O ratios (computed up front), kept where N is nitrified.
        for l in 0..n {
            let nh4 = self.nh4_kg_ha[l].max(0.0);
            if nh4 == 0.0 {
                // Nothing to nitrify: every term below would be 0.
                continue;
            }
            let frac = nitrification_fraction_with(
                st_c[l],
                sw[l],
                layers.dul[l],
                layers.sat[l],
                consts.nitrification_ph_factor[l],
            );
            let avail = (self.nh4_kg_ha[l] + d.nh4[l]).max(0.0);
            let nitrified = (frac * nh4).min(avail);
            // Gas losses only when N was nitrified.
            let (n2o, no) = if nitrified > 1e-6 {
                no_n2o_ratio_out[l] = ratios[l];
                nitrification_gas_at_ratio_kg_ha(nitrified, ratios[l], rain_pulse)
            } else {
                (0.0, 0.0)
            };
            d.nh4[l] -= nitrified;
            d.no3[l] += nitrified - n2o - no;
            day.nitrified_kg_ha += nitrified;
            day.gaseous_kg_ha += n2o + no;
        }
    }

    /// Denitrification of the start-of-day nitrate, limited to what is left after today's
    /// losses; its N2O share makes NO at the layer's NO:N2O ratio, taken from NH4 (SoilNi).
    #[allow(clippy::too_many_arguments)]
    fn denitrify(
        &mut self,
        layers: &SoilLayers,
        consts: &SoilConstants,
        sw: &[f64; MAX_LAYERS],
        st_c: &[f64; MAX_LAYERS],
        no_n2o_ratio: &[f64; MAX_LAYERS],
        d: &mut Deltas,
        day: &mut NitrogenDay,
    ) {
        for l in 0..layers.n.min(self.n_layers).min(MAX_LAYERS) {
            let wet = sw[l] > layers.dul[l];
            if !wet {
                // Not wet: no denitrification, and the wet-day count restarts (the first
                // test of `denitrification_kg_ha`, made here before building its inputs).
                self.wet_days[l] = 0;
                continue;
            }
            let layer = DenitLayer {
                no3_kg_ha: self.no3_kg_ha[l],
                kg_ha_per_ppm: layers.kg_ha_per_ppm(l),
                sw: sw[l],
                dul: layers.dul[l],
                sat: layers.sat[l],
                st_c: st_c[l],
                humus_c_kg_ha: self.organic.humus_c_kg_ha[l],
                fom_c_kg_ha: 0.4 * self.organic.fom_total_kg_ha(l),
            };
            let Some(rate) = denitrification::denitrification_kg_ha(&layer, &mut self.wet_days[l])
            else {
                continue;
            };
            let avail = (self.no3_kg_ha[l] + d.no3[l].min(0.0)).max(0.0);
            let lost = rate.min(avail);
            d.no3[l] -= lost;
            day.denitrified_kg_ha += lost;
            let poros = consts.porosity[l];
            let wfps = (sw[l] / poros).min(1.0);
            let no3_ppm = self.no3_kg_ha[l] / layers.kg_ha_per_ppm(l);
            let n2o = denitrification::denitrification_n2o_kg_ha(
                lost,
                no3_ppm,
                wfps,
                &mut self.wet80_days[l],
            );
            let nh4_avail = (self.nh4_kg_ha[l] + d.nh4[l]).max(0.0);
            let no = (no_n2o_ratio[l] * n2o).min(nh4_avail).max(0.0);
            d.nh4[l] -= no;
            day.gaseous_kg_ha += no;
        }
    }

    /// Nitrate in the profile, kg N/ha.
    pub fn no3_total_kg_ha(&self) -> f64 {
        self.no3_kg_ha[..self.n_layers].iter().sum()
    }

    /// Ammonium in the profile, kg N/ha.
    pub fn nh4_total_kg_ha(&self) -> f64 {
        self.nh4_kg_ha[..self.n_layers].iter().sum()
    }

    /// Mineral N (NO3 + NH4, including fertilizer applied but not yet integrated), kg N/ha.
    pub fn mineral_n_kg_ha(&self) -> f64 {
        let pending = self.pending.add_in_layer_order(-0.0, &[0, 1]);
        self.no3_total_kg_ha() + self.nh4_total_kg_ha() + pending
    }

    /// Urea in the profile (including pending fertilizer urea), kg N/ha.
    pub fn urea_total_kg_ha(&self) -> f64 {
        let pools: f64 = self.urea_kg_ha[..self.n_layers].iter().sum();
        self.pending.add_in_layer_order(pools, &[2])
    }

    /// All N in the soil (mineral + urea + organic), kg N/ha, for mass balance.
    pub fn total_n_kg_ha(&self) -> f64 {
        self.mineral_n_kg_ha() + self.urea_total_kg_ha() + self.organic.total_n_kg_ha(self.n_layers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::management::iuaf9901_initial_layers;
    use crate::inputs::soil_profile::SoilProfile;

    /// `days` of soil N at field capacity and 25 °C without water flow under `surface`, and
    /// the N volatilised in them.
    fn volatilised_kg_ha(
        n: &mut SoilNitrogen,
        layers: &SoilLayers,
        surface: Option<&SurfaceDay>,
        days: usize,
    ) -> f64 {
        let consts = SoilConstants::new(layers);
        let sw = layers.dul;
        let st_c = [25.0; MAX_LAYERS];
        let ratios = n.no_n2o_ratios(layers, &consts, &sw);
        let no_flow = WaterFluxes {
            runoff_mm: 0.0,
            infiltration_mm: 0.0,
            irrigation_mm: 0.0,
            drainage_mm: 0.0,
            flux_down_mm: [0.0; MAX_LAYERS],
        };
        let before = n.totals.volatilized_kg_ha;
        for _ in 0..days {
            n.daily_with(
                layers,
                &consts,
                &sw,
                &ratios,
                &st_c,
                &no_flow,
                &[0.0; MAX_LAYERS],
                surface,
            );
        }
        n.totals.volatilized_kg_ha - before
    }

    #[test]
    fn the_surface_weather_acts_only_through_a_surface_film() {
        let layers = SoilLayers::from_profile(&SoilProfile::isuv950008()).unwrap();
        let sunny = SurfaceDay {
            srad_mj_m2: 25.0,
            tmax_c: 32.0,
            tmin_c: 18.0,
            es_mm: 4.0,
            ..SurfaceDay::without_weather(25.0, layers.dul[0])
        };
        let start = SoilNitrogen::new(&layers, &iuaf9901_initial_layers(), 0.0);
        // Urea injected or incorporated leaves nothing on the surface: no film, no ammonia, and
        // the day's surface (or none) changes nothing.
        let mut buried = [start.clone(), start.clone()];
        for (n, surface) in buried.iter_mut().zip([Some(&sunny), None]) {
            n.apply_fertilizer_placed(&layers, 100.0, "FE005", 20.0, Placement::Deep);
            n.apply_fertilizer_placed(&layers, 50.0, "FE005", 10.0, Placement::Incorporated);
            assert_eq!(volatilised_kg_ha(n, &layers, surface, 5), 0.0);
            assert!(!n.film.active);
        }
        assert_eq!(buried[0], buried[1]);
        // Urea broadcast on the surface starts the film, which loses ammonia in the sun and
        // evaporation of the day it is given, and less on a sunless day without evaporation.
        let mut broadcast = [start.clone(), start];
        for n in &mut broadcast {
            n.apply_fertilizer_placed(&layers, 100.0, "FE005", 0.0, Placement::Surface);
            assert!(n.film.active);
        }
        let [sunny_n, dark_n] = &mut broadcast;
        let sunny_kg_ha = volatilised_kg_ha(sunny_n, &layers, Some(&sunny), 5);
        let dark_kg_ha = volatilised_kg_ha(dark_n, &layers, None, 5);
        assert!(sunny_kg_ha > 0.0, "{sunny_kg_ha}");
        assert_ne!(sunny_kg_ha, dark_kg_ha);
    }
}
