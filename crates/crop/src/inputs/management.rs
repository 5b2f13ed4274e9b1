//! Crop management: dates, population, fertilizer, initial soil conditions.

use crate::fertilizer::Placement;
use cropcrl_weather::Date;
use serde::{Deserialize, Serialize};

/// One fertilizer application.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FertilizerEvent {
    /// Day of application.
    pub date: Date,
    /// Amount of N, kg N/ha.
    pub n_kg_ha: f64,
    /// DSSAT material code (FMCD), e.g. `FE004` anhydrous ammonia, `FE005` urea, `FE001` ammonium nitrate.
    pub material: String,
    /// Placement depth, cm.
    pub depth_cm: f64,
    /// How it enters the soil (FileX FACD); cropcrl's own configurations place at the depth.
    #[serde(default)]
    pub placement: Placement,
}

/// Initial soil water and mineral N of one layer (the FileX `@C ICBL SH2O SNH4 SNO3` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InitialLayer {
    /// ICBL: layer bottom depth, cm.
    pub bottom_cm: f64,
    /// SH2O: volumetric water, cm3/cm3.
    pub sw: f64,
    /// SNH4: ammonium, g N/Mg soil (ppm).
    pub nh4_ppm: f64,
    /// SNO3: nitrate, g N/Mg soil (ppm).
    pub no3_ppm: f64,
}

/// Everything the farmer decides, plus the initial state of the field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Management {
    /// Simulation start; initial conditions hold on this day.
    pub start_date: Date,
    pub plant_date: Date,
    /// Plants per m2 at emergence (PPOE).
    pub population_pl_m2: f64,
    /// Row spacing, cm.
    pub row_spacing_cm: f64,
    /// Sowing depth, cm.
    pub sowing_depth_cm: f64,
    /// Scheduled fertilizer (more can be given day by day through `Simulation::step`).
    pub fertilizer: Vec<FertilizerEvent>,
    pub initial_layers: Vec<InitialLayer>,
    /// Initial root residue, kg/ha (ICRT).
    pub initial_root_residue_kg_ha: f64,
    /// Irrigation: dated events and automatic irrigation (none by default: rainfed).
    #[serde(default)]
    pub irrigation: Irrigation,
    /// Crop residue on the surface at the start (FileX ICRES ICREN ICRIP ICRID).
    #[serde(default)]
    pub initial_surface_residue: Option<SurfaceResidue>,
    /// Residue and organic fertilizer applications (FileX `*RESIDUES AND ORGANIC FERTILIZER`).
    #[serde(default)]
    pub organic_applications: Vec<OrganicApplication>,
    /// Which stresses are simulated (FileX simulation options WATER and NITRO).
    #[serde(default)]
    pub switches: SimulationSwitches,
}

/// One irrigation application.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IrrigationEvent {
    /// Day of application.
    pub date: Date,
    /// Water applied, mm (IRVAL), before the application efficiency.
    pub amount_mm: f64,
    /// DSSAT operation code (IROP), e.g. `IR001` furrow, `IR004` sprinkler, `IR005` drip.
    pub operation: String,
}

/// Irrigation of a treatment (FileX `*IRRIGATION AND WATER MANAGEMENT`, simulation-control
/// option IRRIG and the `AUTOMATIC MANAGEMENT` `IRRIGATION` line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Irrigation {
    /// Dated applications (IRRIG = R, or IRRIG = D converted to dates).
    pub events: Vec<IrrigationEvent>,
    /// EFIR: fraction of the applied water that reaches the soil, 0..1.
    pub efficiency: f64,
    /// Automatic irrigation (IRRIG = A or F), when the treatment uses it.
    pub automatic: Option<AutoIrrigation>,
}

impl Default for Irrigation {
    fn default() -> Irrigation {
        Irrigation {
            events: Vec::new(),
            efficiency: 1.0,
            automatic: None,
        }
    }
}

/// How much automatic irrigation applies per event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutoIrrigationAmount {
    /// IRRIG = A: refill the managed depth to ITHRU % of its available water.
    Refill,
    /// IRRIG = F: a fixed IRAMT mm per event.
    FixedMm(f64),
}

/// DSSAT automatic irrigation (the FileX `AUTOMATIC MANAGEMENT` `IRRIGATION` line): irrigate
/// when the available water of the top `management_depth_cm` falls below `threshold_pct`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AutoIrrigation {
    /// IMDEP: managed soil depth, cm.
    pub management_depth_cm: f64,
    /// ITHRL: threshold, % of the available water (DUL - LL) of the managed depth.
    pub threshold_pct: f64,
    /// ITHRU: refill target, % of the available water of the managed depth.
    pub refill_pct: f64,
    /// IROFF: a growth stage code `GSnnn` (`GS000`: at maturity). DSSAT 4.8 uses it to switch
    /// between several automatic lines; with one line (this type) it irrigates from the
    /// simulation start to maturity whatever the code, and so does the simulator.
    pub end_stage: String,
    /// IMETH: operation code of the applications.
    pub operation: String,
    /// Refill, or a fixed amount (IRAMT) per event.
    pub amount: AutoIrrigationAmount,
    /// IREFF: application efficiency, 0..1.
    pub efficiency: f64,
}

/// Surface crop residue at the start of the simulation (FileX initial conditions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceResidue {
    /// ICRES: residue dry matter, kg/ha.
    pub mass_kg_ha: f64,
    /// ICREN: N concentration, %.
    pub n_pct: f64,
    /// ICRIP: share incorporated into the soil, %.
    pub incorporated_pct: f64,
    /// ICRID: incorporation depth, cm.
    pub depth_cm: f64,
}

/// One residue or organic fertilizer application (FileX `*RESIDUES AND ORGANIC FERTILIZER`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrganicApplication {
    /// RDATE.
    pub date: Date,
    /// RCOD: material code, e.g. `RE001` (crop residue), `RE003` (manure).
    pub material: String,
    /// RAMT: dry matter, kg/ha.
    pub mass_kg_ha: f64,
    /// RESN: N concentration, %.
    pub n_pct: f64,
    /// RINP: share incorporated, %.
    pub incorporated_pct: f64,
    /// RDEP: incorporation depth, cm.
    pub depth_cm: f64,
}

/// Which limitations are simulated (FileX `OPTIONS` WATER and NITRO; `N` turns one off, so the
/// crop suffers no water or no nitrogen stress).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimulationSwitches {
    pub water: bool,
    pub nitrogen: bool,
}

impl Default for SimulationSwitches {
    fn default() -> SimulationSwitches {
        SimulationSwitches {
            water: true,
            nitrogen: true,
        }
    }
}

/// Anhydrous ammonia, as in the reference runs.
pub const DEFAULT_FERT_MATERIAL: &str = "FE004";
/// Depth of the reference runs' fertilizer placement, cm.
pub const DEFAULT_FERT_DEPTH_CM: f64 = 20.0;

impl Management {
    /// The set-up of the DSSAT reference grid for `year` (IUAF9901.MZX treatment 1 with
    /// start on DOY 115, planting on DOY 147, 76 cm rows, 4 cm deep), no fertilizer.
    pub fn ames_reference(year: i32, population_pl_m2: f64) -> Management {
        let day = |doy| Date::new(year, doy).expect("valid day of year");
        Management {
            start_date: day(115),
            plant_date: day(147),
            population_pl_m2,
            row_spacing_cm: 76.0,
            sowing_depth_cm: 4.0,
            fertilizer: Vec::new(),
            initial_layers: iuaf9901_initial_layers(),
            initial_root_residue_kg_ha: 200.0,
            irrigation: Irrigation::default(),
            initial_surface_residue: None,
            organic_applications: Vec::new(),
            switches: SimulationSwitches::default(),
        }
    }

    /// Add an application `dap` days after planting (0 = at planting).
    pub fn with_fertilizer_at_dap(mut self, dap: i64, n_kg_ha: f64) -> Management {
        self.fertilizer.push(FertilizerEvent {
            date: self.plant_date.add_days(dap),
            n_kg_ha,
            material: DEFAULT_FERT_MATERIAL.into(),
            depth_cm: DEFAULT_FERT_DEPTH_CM,
            placement: Placement::AtDepth,
        });
        self
    }
}

/// The initial profile of IUAF9901.MZX (`*INITIAL CONDITIONS`, level 1).
pub fn iuaf9901_initial_layers() -> Vec<InitialLayer> {
    [
        (15.0, 0.189, 0.0, 1.0),
        (20.0, 0.189, 0.0, 0.5),
        (50.0, 0.228, 0.0, 0.0),
        (71.0, 0.31, 0.0, 0.0),
        (100.0, 0.32, 0.0, 0.0),
        (126.0, 0.28, 0.0, 0.0),
        (151.0, 0.28, 0.0, 0.0),
    ]
    .into_iter()
    .map(|(bottom_cm, sw, nh4_ppm, no3_ppm)| InitialLayer {
        bottom_cm,
        sw,
        nh4_ppm,
        no3_ppm,
    })
    .collect()
}
