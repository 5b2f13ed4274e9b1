//! The CERES-Maize plant: one day of growth after phenology (DSSAT 4.8 `MZ_GROSUB` order):
//! stress factors, assimilation, leaf appearance, stage-wise partitioning to leaf, stem, ear,
//! grain and roots, senescence, crop failure rules, N demand and N partitioning.

use crate::co2::co2_effect;
use crate::grain::{grain_growth, grain_n_concentration, kernel_number, relative_fill_rate};
use crate::growth::{assimilation, saturation_factor, AssimilationInput};
use crate::inputs::cultivar::{Cultivar, Ecotype};
use crate::inputs::species::Species;
use crate::leaf_area::{
    area_of_leaf_weight, expansion_after_tassel_initiation, expansion_induction,
    expansion_juvenile, phyllochron_fraction, senescence_fraction, SenescenceDrivers,
};
use crate::phenology::Phenology;
use crate::plant_nitrogen::{
    critical_tops_n, minimum_tops_n, n_demand, partition_uptake, DemandInput, NDemand, NFactors,
};
use crate::roots::Roots;
use crate::simulation::MAX_LAYERS;
use crate::soil_layers::SoilLayers;

/// Thermal time before silking at which the ear starts to grow (BSGDD), °C·d.
const EAR_GROWTH_START_TT: f64 = 250.0;

/// How the crop ended early, if it did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CropFailure {
    Cold,
    Drought,
    /// No germination (dry seed bed) or no emergence (seed reserves exhausted).
    Seed,
}

/// Plant state (per plant unless noted; fixed size, `Copy`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    pub phenology: Phenology,
    pub roots: Roots,
    /// Plants/m2 (0 before planting) and ears/m2.
    pub plants_m2: f64,
    pub ears_m2: f64,
    /// Organ dry weights, g/plant.
    pub leaf_wt_g: f64,
    pub stem_wt_g: f64,
    pub ear_wt_g: f64,
    pub grain_wt_g: f64,
    pub root_wt_g: f64,
    pub seed_reserve_g: f64,
    /// STOVWT of the previous integration, g/plant (DSSAT's N routine sees yesterday's value).
    pub stover_wt_g: f64,
    /// Leaf area, cm2/plant: total expanded (PLA), senesced (SENLA), normal senescence (SLAN).
    pub pla_cm2: f64,
    pub senla_cm2: f64,
    pub slan_cm2: f64,
    pub lai: f64,
    pub lai_max: f64,
    /// Phyllochrons completed (CUMPH), oldest expanding leaf (XN), leaf number (LEAFNO).
    pub cumph: f64,
    pub xn: f64,
    pub leaf_no: u32,
    /// Leaf number at tassel initiation (XNTI).
    pub xnti: f64,
    /// Thermal time since ear growth started (CUMDTTEG), °C·d.
    pub ear_tt: f64,
    /// Stem weight limits during grain fill (SWMIN, SWMAX), g/plant.
    pub stem_min_g: f64,
    pub stem_max_g: f64,
    /// Assimilation summed over stage 4 (SUMP), g/plant.
    pub sump_g: f64,
    /// Kernels per plant (GPP).
    pub kernels_per_plant: f64,
    /// Grain growth of the last day with assimilation (GROGRN), g/plant/day: DSSAT keeps it
    /// (a SAVEd local) on days without assimilation, when stem reserves go on filling grain.
    pub grain_growth_g: f64,
    /// Today's assimilation, g/plant, and root growth (GRORT, kept into stage 6 as in DSSAT).
    pub carbo_g: f64,
    pub root_growth_g: f64,
    /// Nitrogen: stover, root, grain N (g/plant); concentrations (g/g).
    pub stover_n_g: f64,
    pub root_n_g: f64,
    pub grain_n_g: f64,
    pub tanc: f64,
    pub ranc: f64,
    pub tmnc: f64,
    pub vanc: f64,
    pub vmnc: f64,
    pub nfactors: NFactors,
    /// Cumulative N uptake, kg N/ha, and today's, kg N/ha.
    pub n_uptake_cum_kg_ha: f64,
    pub n_uptake_today_kg_ha: f64,
    /// Stress factors of the day (1 = none).
    pub swfac: f64,
    pub turfac: f64,
    /// Counters: slow grain fill (EMAT), no assimilation (CMAT), cold days (ICOLD),
    /// severe drought days (NWSD), saturated days per layer.
    pub slow_fill_days: u32,
    pub no_carbo_days: u32,
    pub cold_days: u32,
    pub drought_days: u32,
    pub saturated_days: [f64; MAX_LAYERS],
    /// First day of effective grain fill (DSSAT's ICSDUR == 1 then): kernel number N check.
    pub first_fill_day: bool,
    pub failure: Option<CropFailure>,
    /// The slowed-grain-filling (or no-assimilation) early maturity rule fired.
    pub early_maturity: bool,
}

/// Everything the plant needs from its environment for one day.
#[derive(Debug, Clone, Copy)]
pub struct PlantDay {
    pub tmax_c: f64,
    pub tmin_c: f64,
    pub srad_mj_m2: f64,
    pub co2_ppm: f64,
    pub swfac: f64,
    pub turfac: f64,
    /// Light interception coefficient LIFAC of the row spacing and population
    /// ([`light_extinction`](crate::growth::light_extinction)).
    pub lifac: f64,
    pub slpf: f64,
    pub dap: i32,
}

/// Static parameters of the crop.
#[derive(Debug, Clone, Copy)]
pub struct CropParams<'a> {
    pub cultivar: &'a Cultivar,
    pub ecotype: &'a Ecotype,
    pub species: &'a Species,
}

impl Plant {
    pub fn new() -> Plant {
        Plant {
            phenology: Phenology::new(),
            roots: Roots::new(),
            plants_m2: 0.0,
            ears_m2: 0.0,
            leaf_wt_g: 0.0,
            stem_wt_g: 0.0,
            ear_wt_g: 0.0,
            grain_wt_g: 0.0,
            root_wt_g: 0.0,
            seed_reserve_g: 0.0,
            stover_wt_g: 0.0,
            pla_cm2: 0.0,
            senla_cm2: 0.0,
            slan_cm2: 0.0,
            lai: 0.0,
            lai_max: 0.0,
            cumph: 0.0,
            xn: 0.0,
            leaf_no: 0,
            xnti: 0.0,
            ear_tt: 0.0,
            stem_min_g: 0.0,
            stem_max_g: 0.0,
            sump_g: 0.0,
            kernels_per_plant: 0.0,
            grain_growth_g: 0.0,
            carbo_g: 0.0,
            root_growth_g: 0.0,
            stover_n_g: 0.0,
            root_n_g: 0.0,
            grain_n_g: 0.0,
            tanc: 0.0,
            ranc: 0.0,
            tmnc: 0.0,
            vanc: 0.0,
            vmnc: 0.0,
            nfactors: NFactors::NONE,
            n_uptake_cum_kg_ha: 0.0,
            n_uptake_today_kg_ha: 0.0,
            swfac: 1.0,
            turfac: 1.0,
            slow_fill_days: 0,
            no_carbo_days: 0,
            cold_days: 0,
            drought_days: 0,
            saturated_days: [0.0; MAX_LAYERS],
            first_fill_day: false,
            failure: None,
            early_maturity: false,
        }
    }

    /// Whether the plant grows today (emerged, not yet mature).
    pub fn is_growing(&self) -> bool {
        (1..=6).contains(&self.phenology.istage)
    }

    /// Above-ground dry weight, kg/ha (CWAD).
    pub fn tops_kg_ha(&self) -> f64 {
        (self.leaf_wt_g + self.stem_wt_g + self.ear_wt_g) * self.plants_m2 * 10.0
    }

    /// Grain dry weight, kg/ha (GWAD, HWAM at maturity): grain per ear times ears.
    pub fn grain_kg_ha(&self) -> f64 {
        self.grain_wt_g * self.ears_m2 * 10.0
    }

    /// N in tops (stover + grain), kg N/ha (CNAD).
    pub fn tops_n_kg_ha(&self) -> f64 {
        (self.stover_n_g + self.grain_n_g) * self.plants_m2 * 10.0
    }

    /// Grain N, kg N/ha (GNAM).
    pub fn grain_n_kg_ha(&self) -> f64 {
        self.grain_n_g * self.ears_m2 * 10.0
    }

    /// Grain N concentration, %.
    pub fn grain_n_pct(&self) -> f64 {
        if self.grain_wt_g > 0.0 {
            self.grain_n_g / self.grain_wt_g * 100.0
        } else {
            0.0
        }
    }

    /// Kernels per m2 (H#AM) and kernel weight, g (HWUM).
    pub fn kernels_m2(&self) -> f64 {
        self.kernels_per_plant * self.ears_m2
    }

    pub fn kernel_wt_g(&self) -> f64 {
        if self.kernels_per_plant > 0.0 {
            self.grain_wt_g / self.kernels_per_plant
        } else {
            0.0
        }
    }

    /// Emergence: seedling organ weights, leaf area and N from the species file.
    fn emerge(&mut self, sp: &Species) {
        self.stem_wt_g = sp.stem_wt_emerg_g;
        self.root_wt_g = sp.root_wt_emerg_g;
        self.leaf_wt_g = sp.leaf_wt_emerg_g;
        self.stover_wt_g = self.leaf_wt_g + self.stem_wt_g;
        self.seed_reserve_g = sp.seed_reserve_emerg_g;
        self.leaf_no = sp.leaf_no_emerg as u32;
        self.pla_cm2 = sp.leaf_area_emerg_cm2;
        self.senla_cm2 = 0.0;
        self.lai = self.plants_m2 * self.pla_cm2 * 1e-4;
        self.cumph = 0.514;
        self.grain_n_g = 0.0;
        self.tanc = sp.tance;
        self.ranc = sp.rance;
        self.root_n_g = self.ranc * self.root_wt_g;
        self.stover_n_g = self.stover_wt_g * self.tanc;
    }

    /// Stage-change initialisations of MZ_GROSUB (STGDOY checks) and kernel number (MZ_PHENOL).
    fn on_stage_completed(&mut self, stage: u8, p: &CropParams) {
        match stage {
            9 => self.emerge(p.species),
            2 => self.ears_m2 = self.plants_m2,
            3 => {
                self.stem_min_g = self.stem_wt_g * 0.85;
                self.sump_g = 0.0;
            }
            4 => {
                let (gpp, ears) = kernel_number(
                    self.sump_g,
                    self.phenology.days_in_stage4,
                    p.cultivar.g2,
                    self.plants_m2,
                );
                self.kernels_per_plant = gpp;
                self.ears_m2 = ears;
                self.stem_max_g = self.stem_wt_g;
                self.vanc = self.tanc;
                self.vmnc = self.tmnc;
                self.slow_fill_days = 0;
                self.first_fill_day = true;
            }
            _ => {}
        }
    }

    /// Phenology of the day (from planting on).
    pub fn develop(
        &mut self,
        input: &crate::phenology::PhenologyInput,
        p: &CropParams,
        sowing_depth_cm: f64,
        dap: i32,
    ) {
        self.phenology
            .update(input, p.cultivar, p.ecotype, sowing_depth_cm, dap);
        if self.phenology.completed_today == Some(2) {
            // Leaf number at tassel initiation.
            self.xnti = self.xn;
        }
        if self.phenology.seed_failed && self.failure.is_none() {
            self.failure = Some(CropFailure::Seed);
            self.plants_m2 = 0.0;
            return;
        }
        if let Some(stage) = self.phenology.completed_today {
            self.on_stage_completed(stage, p);
        }
    }

    /// Growth of the day (MZ_GROSUB integration). Returns the N demand, kg N/ha, for the soil;
    /// call [`Plant::take_up_n`] with the soil's answer afterwards.
    pub fn grow(
        &mut self,
        day: &PlantDay,
        p: &CropParams,
        layers: &SoilLayers,
        sw: &[f64; MAX_LAYERS],
    ) -> GrowthDay {
        let none = GrowthDay::default();
        self.n_uptake_today_kg_ha = 0.0;
        let ph = self.phenology;
        if !(1..=5).contains(&ph.istage) || self.plants_m2 <= 0.01 {
            self.swfac = 1.0;
            self.turfac = 1.0;
            return none;
        }
        let sp = p.species;
        let cul = p.cultivar;
        let tmean = (day.tmax_c + day.tmin_c) * 0.5;
        let xstage = ph.xstage;
        let tcnp = critical_tops_n(sp, xstage);
        if xstage < 4.0 {
            self.tmnc = minimum_tops_n(xstage);
        }
        self.nfactors = NFactors::from_concentrations(self.tanc, tcnp, self.tmnc);
        let nf = self.nfactors;
        self.swfac = day.swfac;
        self.turfac = day.turfac;
        let satfac = saturation_factor(
            layers,
            sw,
            &self.roots.rlv_cm_cm3,
            sp.pormin,
            &mut self.saturated_days,
        );
        let (pcarb, carbo) = assimilation(
            sp,
            &AssimilationInput {
                srad_mj_m2: day.srad_mj_m2,
                tmax_c: day.tmax_c,
                tmin_c: day.tmin_c,
                lai: self.lai,
                plants_m2: self.plants_m2,
                lifac: day.lifac,
                rue_g_mj: p.ecotype.rue_g_mj,
                co2_factor: co2_effect(sp, day.co2_ppm),
                swfac: self.swfac,
                nstres: nf.nstres,
                slpf: day.slpf,
            },
        );
        self.carbo_g = carbo;
        // Leaf tip appearance (stages 1-3).
        let mut ti = 0.0;
        if ph.istage <= 3 {
            ti = phyllochron_fraction(ph.dtt, cul.phint, self.cumph);
            self.cumph += ti;
            self.xn = self.cumph + 1.0;
            self.leaf_no = self.xn as u32;
        }
        let expansion_stress = self.turfac.min(1.0 - satfac);
        match ph.istage {
            1 => self.grow_juvenile(ti, carbo, expansion_stress, ph.sumdtt),
            2 => self.grow_induction(ti, carbo, expansion_stress.min(nf.agefac), ph.sumdtt),
            3 => self.grow_to_silking(ti, carbo, expansion_stress.min(nf.agefac), p),
            4 => self.grow_to_grain_fill(carbo, expansion_stress.min(nf.agefac), ph.dtt, ph.sumdtt),
            _ => self.fill_grain(carbo, tmean, p),
        }
        self.senesce(sp, day.tmin_c);
        self.check_failure(p.ecotype, day.tmin_c, day.dap);
        // N demand for the soil (MZ_NUPTAK), from potential growth split like today's.
        let c = if self.carbo_g <= 0.0 {
            0.001
        } else {
            self.carbo_g
        };
        let new_tops = pcarb * (1.0 - self.root_growth_g / c);
        let new_roots = pcarb * self.root_growth_g / c;
        if self.root_wt_g > 0.0 {
            self.ranc = self.root_n_g / self.root_wt_g;
        }
        if self.stover_wt_g > 0.0 {
            self.tanc = self.stover_n_g / self.stover_wt_g;
        }
        let demand = n_demand(&DemandInput {
            stover_wt_g: self.stover_wt_g,
            root_wt_g: self.root_wt_g,
            tanc: self.tanc,
            ranc: self.ranc,
            tcnp,
            rcnp: sp.rcnp,
            new_tops_g: new_tops,
            new_roots_g: new_roots,
            xstage,
        });
        GrowthDay {
            grew: true,
            demand,
            demand_kg_ha: demand.total_g() * self.plants_m2 * 10.0,
        }
    }

    /// Juvenile phase: leaf area drives leaf weight; roots get the rest (at least 25 %),
    /// the seed reserve buffers the difference.
    fn grow_juvenile(&mut self, ti: f64, carbo: f64, stress: f64, sumdtt: f64) {
        let plag = expansion_juvenile(self.xn, ti, stress);
        self.pla_cm2 += plag;
        // Leaf weight from leaf area, g/plant ((PLA/250)^1.25).
        let new_leaf_wt = (self.pla_cm2 / 250.0).powf(1.25).max(self.leaf_wt_g);
        let mut grolf = new_leaf_wt - self.leaf_wt_g;
        let mut grort = carbo - grolf;
        if grort <= 0.25 * carbo {
            grort = carbo * 0.25;
            self.seed_reserve_g += carbo - grolf - grort;
            if self.seed_reserve_g <= 0.0 {
                self.seed_reserve_g = 0.0;
                grolf = carbo * 0.75;
                self.pla_cm2 = area_of_leaf_weight(self.leaf_wt_g + grolf);
            }
        }
        self.leaf_wt_g += grolf;
        if grolf > 0.0 {
            self.slan_cm2 = sumdtt * self.pla_cm2 / 10000.0;
        }
        self.leaf_wt_g -= self.slan_cm2 / 600.0;
        self.root_growth_g = grort;
    }

    /// End of juvenile phase to tassel initiation: leaves take up to 75 % of assimilate.
    fn grow_induction(&mut self, ti: f64, carbo: f64, stress: f64, sumdtt: f64) {
        let plag = expansion_induction(self.xn, ti, stress);
        self.pla_cm2 += plag;
        let new_leaf_wt = (self.pla_cm2 / 267.0).powf(1.25);
        let mut grolf = new_leaf_wt - self.leaf_wt_g;
        if grolf >= carbo * 0.75 {
            grolf = carbo * 0.75;
            self.pla_cm2 = area_of_leaf_weight(self.leaf_wt_g + grolf);
        }
        self.root_growth_g = carbo - grolf;
        self.leaf_wt_g += grolf;
        self.slan_cm2 = sumdtt * self.pla_cm2 / 10000.0;
        self.leaf_wt_g -= self.slan_cm2 / 600.0;
    }

    /// Tassel initiation to silking: leaf, stem and (from 250 °C·d before silking) ear growth.
    fn grow_to_silking(&mut self, ti: f64, carbo: f64, stress: f64, p: &CropParams) {
        let ph = &self.phenology;
        let phint = p.cultivar.phint;
        // No new leaf tips while the last leaf expands (JIL 2005).
        if ph.sumdtt > ph.p3 - 2.0 * phint {
            self.cumph -= ti;
        }
        self.xn = self.cumph + 1.0;
        self.leaf_no = self.xn as u32;
        let mut groear = if ph.sumdtt >= ph.p3 - EAR_GROWTH_START_TT {
            self.ear_tt = ph.sumdtt - (ph.p3 - EAR_GROWTH_START_TT);
            // Logistic share of assimilate to the ear (JIL 2006).
            0.81 / (1.0 + (-0.02 * (self.ear_tt - 210.0)).exp()) * carbo
        } else {
            self.ear_tt = 0.0;
            0.0
        };
        let plag = expansion_after_tassel_initiation(self.xn, ti, ph.tlno, stress);
        let mut grolf = 0.00116 * plag * self.pla_cm2.powf(0.25);
        let mut grostm = if self.xn < ph.tlno - 2.9999 {
            grolf * 0.0182 * (self.xn - self.xnti).powi(2)
        } else {
            3.0 * 3.1 * ti * stress
        };
        if grostm > groear {
            grostm -= groear;
        } else {
            groear = grostm * 0.5;
            grostm *= 0.5;
        }
        let mut grort = carbo - grolf - grostm - groear;
        if grort <= 0.10 * carbo && self.turfac > 0.0 {
            let grf = if grolf > 0.0 || grostm > 0.0 {
                grort = carbo * 0.10;
                carbo * 0.90 / (grostm + grolf + groear)
            } else {
                1.0
            };
            grolf *= grf;
            grostm *= grf;
            groear *= grf;
        }
        self.root_growth_g = grort;
        self.pla_cm2 = area_of_leaf_weight(self.leaf_wt_g + grolf);
        self.leaf_wt_g += grolf;
        self.slan_cm2 = self.pla_cm2 / 1000.0;
        self.leaf_wt_g -= self.slan_cm2 / 600.0;
        self.stem_wt_g += grostm;
        self.ear_wt_g += groear;
    }

    /// Silking to effective grain fill: ear growth; assimilation summed for kernel number.
    fn grow_to_grain_fill(&mut self, carbo: f64, stress: f64, dtt: f64, sumdtt: f64) {
        self.ear_tt += dtt;
        let groear = 0.81 / (1.0 + (-0.02 * (self.ear_tt - 210.0)).exp()) * carbo * stress;
        let mut grort = carbo * 0.08;
        let grostm = if carbo > groear + grort {
            carbo - groear - grort
        } else {
            grort = (carbo - groear) * 0.5;
            grort
        };
        self.root_growth_g = grort;
        self.slan_cm2 = self.pla_cm2 * (0.05 + sumdtt / 200.0 * 0.05);
        self.leaf_wt_g -= self.slan_cm2 / 600.0;
        self.ear_wt_g += groear;
        self.stem_wt_g += grostm;
        self.sump_g += carbo;
    }

    /// Effective grain filling: kernels fill at G3 x RGFILL; stem reserves buffer a deficit;
    /// DSSAT's early-maturity rules when filling or assimilation stops.
    fn fill_grain(&mut self, carbo: f64, tmean: f64, p: &CropParams) {
        let sp = p.species;
        // Without assimilation today the grain grows at the last computed rate, from the stem
        // (MZ_GROSUB stage 5: GROGRN is only recomputed when |CARBO| > 0.0001).
        let mut grogrn = self.grain_growth_g;
        let mut grort = self.root_growth_g;
        if carbo.abs() > 0.0001 {
            self.no_carbo_days = 0;
            let sumdtt = self.phenology.sumdtt;
            self.slan_cm2 = self.pla_cm2 * (0.1 + 0.60 * (sumdtt / p.cultivar.p5).powi(3));
            let rgfill = relative_fill_rate(sp, tmean);
            grogrn = grain_growth(rgfill, self.kernels_per_plant, p.cultivar.g3, self.swfac);
            grort = 0.0;
            if rgfill > sp.rsgr {
                self.slow_fill_days = 0;
            } else {
                self.slow_fill_days += 1;
                if self.slow_fill_days as f64 > sp.rsgrt_d {
                    // "Crop mature due to slowed grain filling".
                    self.phenology.force_end_of_grain_fill(p.cultivar);
                    self.early_maturity = true;
                    self.slow_fill_days = 0;
                }
            }
        } else {
            self.no_carbo_days += 1;
            if self.no_carbo_days as f64 >= sp.carbot_d {
                self.phenology.force_end_of_grain_fill(p.cultivar);
                self.early_maturity = true;
                self.slow_fill_days = 0;
                grort = 0.0;
            }
        }
        let surplus = carbo - grogrn;
        if surplus >= 0.0 {
            self.stem_wt_g += surplus * 0.5;
            grort = surplus * 0.5;
        } else {
            self.stem_wt_g += surplus;
            if self.stem_wt_g <= self.stem_min_g * 1.07 {
                self.stem_wt_g += self.leaf_wt_g * 0.005;
                if self.stem_wt_g < self.stem_min_g {
                    self.stem_wt_g = self.stem_min_g;
                    grogrn = carbo;
                }
            }
        }
        self.root_growth_g = grort;
        self.grain_growth_g = grogrn;
        self.translocate_grain_n(grogrn, tmean, sp);
        self.grain_wt_g += grogrn;
        self.ear_wt_g += grogrn;
        self.stem_wt_g = self.stem_wt_g.min(self.stem_max_g);
        self.first_fill_day = false;
    }

    /// Grain N from labile stover and root N (MZ_GROSUB); on the first fill day kernel number is
    /// also limited by N stress and by the N available.
    fn translocate_grain_n(&mut self, grogrn: f64, tmean: f64, sp: &Species) {
        let nf = self.nfactors;
        let mut nsink = grogrn * grain_n_concentration(self.turfac, tmean, nf.nfac);
        if nsink == 0.0 {
            return;
        }
        let rmnc = 0.75 * sp.rcnp;
        self.ranc = self.ranc.max(rmnc);
        self.vanc = if self.stover_wt_g > 0.0 {
            self.stover_n_g / self.stover_wt_g
        } else {
            0.0
        }
        .max(self.vmnc);
        let pool_tops = self.stover_wt_g * (self.vanc - self.vmnc);
        let pool_roots = self.root_wt_g * (self.ranc - rmnc);
        let labile = 0.15 + 0.25 * nf.nfac;
        let tnlab = labile * pool_tops;
        let rnlab = labile * pool_roots;
        let npool = tnlab + rnlab;
        if self.first_fill_day {
            self.kernels_per_plant =
                (self.kernels_per_plant * nf.ndef3).min(npool / (0.062 * 0.0095));
        }
        let nsdr = npool / nsink;
        if nsdr < 1.0 {
            nsink *= nsdr;
        }
        if nsink > tnlab {
            self.stover_n_g -= tnlab;
            self.root_n_g -= nsink - tnlab;
            if self.root_wt_g > 0.0 {
                self.ranc = self.root_n_g / self.root_wt_g;
            }
        } else {
            self.stover_n_g -= nsink;
            if self.stover_wt_g > 0.0 {
                self.vanc = self.stover_n_g / self.stover_wt_g;
            }
        }
        self.grain_n_g += nsink;
    }

    /// Leaf senescence of the day: at least the normal (age) senescence SLAN.
    fn senesce(&mut self, sp: &Species, tmin_c: f64) {
        let frac = senescence_fraction(
            sp,
            &SenescenceDrivers {
                swfac: self.swfac,
                agefac: self.nfactors.agefac,
                lai: self.lai,
                tmin_c,
            },
        );
        let plas = (self.pla_cm2 - self.senla_cm2) * frac;
        self.senla_cm2 = (self.senla_cm2 + plas).max(self.slan_cm2).min(self.pla_cm2);
        self.lai = (self.pla_cm2 - self.senla_cm2) * self.plants_m2 * 0.0001;
    }

    /// DSSAT's crop failure rules: cold (CDAY days with TMIN <= TSEN, or a dead canopy after a
    /// cold week) and severe drought with no canopy before silking.
    fn check_failure(&mut self, eco: &Ecotype, tmin_c: f64, dap: i32) {
        let istage = self.phenology.istage;
        if tmin_c <= eco.tsen_c {
            self.cold_days += 1;
        } else {
            self.cold_days = 0;
        }
        let dead_canopy = self.leaf_no > 4 && self.lai <= 0.0 && istage <= 4 && self.cold_days > 6;
        if dead_canopy || self.cold_days as f64 >= eco.cday {
            self.phenology.terminate(dap);
            self.failure = Some(CropFailure::Cold);
            return;
        }
        if self.swfac > 0.1 {
            self.drought_days = 0;
        } else {
            self.drought_days += 1;
        }
        if self.lai <= 0.1 && istage < 4 && self.drought_days > 10 {
            self.phenology.terminate(dap);
            self.failure = Some(CropFailure::Drought);
        }
    }

    /// Book today's N uptake (kg N/ha from the soil) and end the day's integration.
    /// Returns the N of senesced roots, kg N/ha, and its root N concentration (g N/g), which
    /// DSSAT returns to the soil organic matter (MZ_NUPTAK `SENESCE`).
    pub fn take_up_n(&mut self, growth: &GrowthDay, uptake_kg_ha: f64) -> (f64, f64) {
        let mut root_loss_kg_ha = 0.0;
        let ranc_before = self.ranc;
        if growth.demand.total_g() > 0.0 && uptake_kg_ha > 0.0 {
            let per_plant = uptake_kg_ha / (self.plants_m2 * 10.0);
            let ptf = self.tops_fraction();
            // Root turnover 0.5 %/day of root N, g N/plant.
            let root_loss = self.ranc * self.root_wt_g * 0.005;
            let (d_tops, d_roots) = partition_uptake(&growth.demand, per_plant, root_loss, ptf);
            root_loss_kg_ha = root_loss * self.plants_m2 * 10.0;
            self.stover_n_g += d_tops;
            self.root_n_g += d_roots;
            if self.stover_wt_g > 0.0 {
                self.tanc = self.stover_n_g / self.stover_wt_g;
            }
            if self.root_wt_g > 0.0 {
                self.ranc = self.root_n_g / (self.root_wt_g * 0.99);
            }
        }
        self.n_uptake_today_kg_ha = uptake_kg_ha;
        self.n_uptake_cum_kg_ha += uptake_kg_ha;
        self.integrate();
        (root_loss_kg_ha, ranc_before)
    }

    fn tops_fraction(&self) -> f64 {
        let tops = self.leaf_wt_g + self.stem_wt_g + self.ear_wt_g;
        let total = tops + self.root_wt_g;
        if total > 0.0 {
            tops / total
        } else {
            0.0
        }
    }

    /// End-of-day state update (MZ_GROSUB "STATE VARIABLES").
    fn integrate(&mut self) {
        // Half of the root assimilate becomes root mass; roots turn over 0.5 %/day.
        self.root_wt_g += 0.5 * self.root_growth_g - 0.005 * self.root_wt_g;
        self.leaf_wt_g = self.leaf_wt_g.max(0.0);
        self.pla_cm2 = self.pla_cm2.max(0.0);
        self.lai = self.lai.max(0.0);
        self.stem_wt_g = self.stem_wt_g.max(0.0);
        self.stover_n_g = self.stover_n_g.max(0.0);
        self.kernels_per_plant = self.kernels_per_plant.max(0.0);
        self.grain_wt_g = self.grain_wt_g.max(0.0);
        self.ear_wt_g = self.ear_wt_g.max(0.0);
        self.root_wt_g = self.root_wt_g.max(0.0);
        self.stover_wt_g = self.leaf_wt_g + self.stem_wt_g;
        self.lai_max = self.lai_max.max(self.lai);
    }
}

impl Default for Plant {
    fn default() -> Self {
        Plant::new()
    }
}

/// What growth asks of the soil today.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowthDay {
    /// Whether the plant grew today (then N uptake and integration follow).
    pub grew: bool,
    pub demand: NDemand,
    /// N demand, kg N/ha.
    pub demand_kg_ha: f64,
}

impl Default for GrowthDay {
    fn default() -> Self {
        GrowthDay {
            grew: false,
            demand: NDemand {
                tops_g: 0.0,
                roots_g: 0.0,
            },
            demand_kg_ha: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grain_fills_from_stem_on_days_without_assimilation() {
        let (cul, eco, sp) = (Cultivar::ib1052(), Ecotype::ib0001(), Species::mzcer048());
        let p = CropParams {
            cultivar: &cul,
            ecotype: &eco,
            species: &sp,
        };
        let mut plant = Plant::new();
        plant.phenology.istage = 5;
        plant.plants_m2 = 7.5;
        plant.kernels_per_plant = 500.0;
        plant.stem_wt_g = 40.0;
        plant.stem_min_g = 30.0;
        plant.stem_max_g = 60.0;
        plant.pla_cm2 = 5000.0;
        // A day with assimilation sets the rate: RGFILL * GPP * G3 with no water stress.
        plant.swfac = 1.0;
        plant.fill_grain(3.0, 22.0, &p);
        let rate = plant.grain_growth_g;
        let expect = grain_growth(relative_fill_rate(&sp, 22.0), 500.0, cul.g3, 1.0);
        assert!((rate - expect).abs() < 1e-12 && rate > 0.5, "{rate}");
        // No assimilation: the grain goes on at that rate, paid for by the stem.
        let (grain, stem) = (plant.grain_wt_g, plant.stem_wt_g);
        plant.fill_grain(0.0, 22.0, &p);
        assert!((plant.grain_wt_g - grain - rate).abs() < 1e-12);
        assert!((stem - plant.stem_wt_g - rate).abs() < 1e-12);
        assert_eq!(plant.no_carbo_days, 1);
        // Once the stem is at its minimum, grain growth is what is assimilated (nothing).
        plant.stem_wt_g = plant.stem_min_g;
        let grain = plant.grain_wt_g;
        plant.fill_grain(0.0, 22.0, &p);
        assert_eq!(plant.grain_wt_g, grain);
        assert_eq!(plant.stem_wt_g, plant.stem_min_g);
        assert_eq!(plant.grain_growth_g, 0.0);
    }
}
