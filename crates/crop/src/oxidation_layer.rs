//! The oxidised surface film of the top soil layer, where surface-applied (unincorporated)
//! fertilizer hydrolyses, nitrifies and loses ammonia to the air: DSSAT-CSM OXLAYER.for (with
//! its exchange with the rest of the layer, EQUIL2.for, and the ammonium sorption, AMTHERM), for
//! a soil that is not flooded.
//!
//! The film is part of the top layer: its urea, NH4 and NO3 are counted in the layer's pools
//! too. Once a fertilizer has been left on the surface (FACD AP001 / AP003) it runs every day
//! of the season, hour by hour for 12 steps in the 10 days after an application or while the
//! algal activity is high, else in one step.

use crate::soil_layers::SoilLayers;

/// DSSAT FertLayers FPI: the upper bound of the film's biological activity index.
const FPI: f64 = 0.5;

/// Today's surface conditions the film responds to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDay {
    pub srad_mj_m2: f64,
    pub tmax_c: f64,
    pub tmin_c: f64,
    /// Soil evaporation, mm (DSSAT's SOIL runs before SPAM: yesterday's).
    pub es_mm: f64,
    /// Leaf area index (yesterday's).
    pub lai: f64,
    /// Surface albedo of soil and mulch (MSALB).
    pub albedo: f64,
    /// Start-of-day soil temperature of the top layer, °C.
    pub st1_c: f64,
    /// Start-of-day water of the top layer, cm3/cm3.
    pub sw1: f64,
}

impl SurfaceDay {
    /// A day without sun, evaporation or canopy at the top layer's `st1_c` and `sw1`.
    pub fn without_weather(st1_c: f64, sw1: f64) -> SurfaceDay {
        SurfaceDay {
            srad_mj_m2: 0.0,
            tmax_c: st1_c,
            tmin_c: st1_c,
            es_mm: 0.0,
            lai: 0.0,
            albedo: 0.13,
            st1_c,
            sw1,
        }
    }
}

/// The top layer's urea, NH4 and NO3 through the film's day, kg N/ha.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopLayerN {
    pub urea: f64,
    pub nh4: f64,
    pub no3: f64,
}

/// The film's state (OXLAYR and OXLAYER's saved locals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OxidationLayer {
    /// Set by the first unincorporated application of the season (Fert_Place UNINCO).
    pub active: bool,
    /// Film thickness OXLT, cm.
    thickness_cm: f64,
    /// Urea, NH4 and NO3 in the film, kg N/ha.
    urea: f64,
    nh4: f64,
    no3: f64,
    /// Saved locals: N index OXNI, algal activity, film pH, NH3 (ppm), the hour's pH before the
    /// urea effect, hourly soil evaporation (mm).
    oxni: f64,
    algal_activity: f64,
    ph: f64,
    nh3_ppm: f64,
    ph_hour: f64,
    es_hour_mm: f64,
    /// Days left in which the film runs hourly after an application (LFD10).
    hourly_days_left: u8,
    /// FERTYPE of the last application (the number of its FEnnn code).
    fert_type: u16,
}

/// Ammonia volatilised and NH4 nitrified in the film today, kg N/ha.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FilmDay {
    pub volatilized_kg_ha: f64,
    pub nitrified_kg_ha: f64,
    pub urea_hydrolyzed_kg_ha: f64,
}

impl OxidationLayer {
    /// The film at the start of the season (OXLAYER SEASINIT), with the top layer's initial
    /// mineral N scaled to its thickness.
    pub fn new(layers: &SoilLayers, top: TopLayerN) -> OxidationLayer {
        let thickness_cm = (0.50 - 0.1 * layers.org_carbon_pct[0]).max(0.001);
        let share = thickness_cm / layers.thickness_cm[0];
        OxidationLayer {
            active: false,
            thickness_cm,
            urea: top.urea * share,
            nh4: top.nh4 * share,
            no3: top.no3 * share,
            oxni: 0.05,
            algal_activity: 0.1,
            ph: layers.ph[0],
            nh3_ppm: 0.0,
            ph_hour: 0.0,
            es_hour_mm: 0.0,
            hourly_days_left: 0,
            fert_type: 0,
        }
    }

    /// An application left on the surface today, of material FE`fert_type`: the film runs from
    /// now on, hourly for the next 10 days.
    pub fn fertilize(&mut self, fert_type: u16) {
        self.active = true;
        self.fert_type = fert_type;
        self.hourly_days_left = 10;
    }

    /// One day (OXLAYER RATE and INTEGR): `top` is the top layer after today's fertilizer and
    /// `added` what of it was left on the film today, [urea, NH4, NO3]. Returns the top layer
    /// afterwards.
    pub fn day(
        &mut self,
        layers: &SoilLayers,
        s: &SurfaceDay,
        top: TopLayerN,
        added: [f64; 3],
        out: &mut FilmDay,
    ) -> TopLayerN {
        if !self.active {
            return top;
        }
        let hourly_window = self.hourly_days_left > 0;
        self.hourly_days_left = self.hourly_days_left.saturating_sub(1);
        let c = FilmConstants::new(layers, self.thickness_cm, s.sw1);
        let mut t = Pools {
            soil: top,
            urea: (self.urea + added[0]),
            nh4: (self.nh4 + added[1]),
            no3: (self.no3 + added[2]),
        };
        let mut nh4_ppm = t.nh4 * c.oxfac;
        let no3_ppm = t.no3 * c.oxfac;
        t.urea = t.urea.min(t.soil.urea);
        t.nh4 = t.nh4.min(t.soil.nh4);
        t.no3 = t.no3.min(t.soil.no3);

        let surad = s.srad_mj_m2 * (1.0 - s.albedo) * (-0.85 * s.lai).exp();
        let oxali = 1.0 - (-surad / 10.0).exp();
        let ali = if s.sw1 == c.sat1 { oxali } else { 1.0 };
        let sti = if s.st1_c < 30.0 {
            (s.st1_c - 15.0) * 0.1
        } else {
            1.0 - (s.st1_c - 30.0) * 0.05
        }
        .min(1.0);
        let swi = if s.sw1 < c.dul1 {
            (c.sat1 - c.dul1) / (c.sat1 - s.sw1)
        } else {
            1.0
        };
        let elag = self.oxni.min(FPI).min(ali).min(sti).min(swi);
        let mut algact = elag * (4.0 - self.algal_activity) * self.algal_activity;
        if s.lai > 1.5 {
            algact = algact.min(ali);
        }
        self.algal_activity = algact.clamp(0.05, 1.0);
        let algact = self.algal_activity;
        let ampes = 0.38 * s.es_mm;
        let daily = !hourly_window && algact < 0.2;
        let (hours, first, last) = if daily { (1, 6, 6) } else { (12, 1, 12) };
        let ak = (0.25 + 0.075 * layers.org_carbon_pct[0]).clamp(0.25, 1.0);
        let ph1 = layers.ph[0];

        for i in first..=last {
            let k = f64::from(if i > 6 { i - 6 } else { 7 - i });
            let htmfac = 0.931 + 0.114 * k - 0.0703 * k * k + 0.0053 * k * k * k;
            let stemp = s.tmin_c + htmfac * (s.tmax_c + 2.0 - s.tmin_c);
            if i <= 6 || i > 9 {
                self.es_hour_mm = ampes * (std::f64::consts::PI * f64::from(i) / 12.0).sin() + 0.08;
            }
            self.es_hour_mm = (s.es_mm / 24.0).max(self.es_hour_mm.abs());
            if i == 6 {
                self.oxni = (nh4_ppm + no3_ppm) / 10.0 + 0.10;
            }
            self.oxni = self.oxni.min(1.0);
            let mut phshift = 0.75 + 2.0 * algact;
            if matches!(self.fert_type, 0..=3 | 8 | 11..=50) && nh4_ppm <= no3_ppm {
                phshift = 0.6;
            }

            // Urea hydrolysis by the film's organic C or algae, whichever is greater.
            let tempfu = (0.04 * stemp - 0.2).clamp(0.0, 1.0);
            let mf = ((s.sw1 - c.ll1 * 0.5) / (c.dul1 - c.ll1 * 0.5)).max(0.0);
            let swf = if s.sw1 >= c.dul1 { 1.0 } else { mf + 0.20 }.clamp(0.0, 1.0);
            let hydrolysed = (ak.max(0.25 * algact) * swf.min(tempfu) * t.urea).min(t.soil.urea);
            t.urea -= hydrolysed;
            t.nh4 += hydrolysed;
            t.soil.urea -= hydrolysed;
            t.soil.nh4 += hydrolysed;
            out.urea_hydrolyzed_kg_ha += hydrolysed;

            if i <= 6 {
                self.ph_hour = ph1 + phshift * (3.1412 * i as f64 / 12.0).sin();
            }
            if mf > 1.5 && self.ph_hour < 7.2 {
                self.ph_hour = 7.2;
            }
            if hydrolysed > 0.001 {
                let molar = hydrolysed * c.oxfac * 0.001 / 14.0;
                let ph_urea = (-molar.log10()).min(10.0);
                self.ph = self.ph_hour + oxali * (10.0 - ph_urea) / 10.0;
            }
            self.ph = self.ph.min(9.0).max(ph1);

            // Ammonia at the surface and its loss to the air.
            let tk = stemp + 273.15;
            nh4_ppm = t.nh4 * c.oxfac;
            if i <= 6 || self.nh3_ppm >= nh4_ppm {
                self.nh3_ppm = nh4_ppm / (1.0 + 10f64.powf(0.09018 + 2729.92 / tk - self.ph));
            }
            if self.nh3_ppm <= 0.00001 && self.nh3_ppm > 0.0 {
                self.nh3_ppm = 0.0;
            }
            if self.nh3_ppm / c.oxfac > t.nh4 {
                self.nh3_ppm = t.nh4 * c.oxfac;
            }
            let wind = 7.15 * self.es_hour_mm;
            let hk = (158.559 - 8621.06 / tk - 25.6767 * tk.ln() + 0.035388 * tk).exp();
            let nh3_pressure = 10.0 * (self.nh3_ppm * 0.001 / 14.0) / hk;
            let lost = if nh3_pressure > 0.0 {
                0.0012 * nh3_pressure + 0.0014 * wind + 0.00086 * nh3_pressure.powi(2) * wind
            } else {
                0.0
            }
            .min(t.nh4);
            out.volatilized_kg_ha += lost;
            t.nh4 -= lost;
            nh4_ppm = t.nh4 * c.oxfac;
            t.soil.nh4 -= lost;

            // Nitrification in the film.
            let tfactor = (-6572.0 / tk + 21.4).exp();
            let wfp = s.sw1 / c.sat1;
            let wf2 = if s.sw1 > c.dul1 {
                -2.5 * wfp + 2.55
            } else if wfp > 0.4 {
                1.0
            } else {
                3.15 * wfp - 0.1
            }
            .clamp(0.0, 1.0);
            let phfact = (0.3 * self.ph - 1.8).clamp(0.0, 1.0);
            let rate = (tfactor * wf2 * phfact / 13.0).min(0.90);
            let mut nitrified = rate * t.nh4 * self.thickness_cm / c.dlayr1;
            t.nh4 = t.nh4.max(0.0);
            if t.nh4 - nitrified <= 0.0 {
                nitrified = t.nh4;
            }
            if nitrified.abs() < 0.00001 {
                nitrified = 0.0;
            }
            nitrified = nitrified.min(t.nh4);
            t.soil.nh4 -= nitrified;
            t.soil.no3 += nitrified;
            t.nh4 -= nitrified;
            t.no3 += nitrified;
            out.nitrified_kg_ha += nitrified;

            // Exchange with the rest of the layer.
            equilibrate(&c, Species::Urea, hours, &mut t.urea, &mut t.soil.urea);
            equilibrate(&c, Species::Nitrate, hours, &mut t.no3, &mut t.soil.no3);
            equilibrate(&c, Species::Ammonium, hours, &mut t.nh4, &mut t.soil.nh4);
        }
        self.urea = t.urea.max(0.0);
        self.nh4 = t.nh4.max(0.0);
        self.no3 = t.no3.max(0.0);
        TopLayerN {
            urea: t.soil.urea.max(0.0),
            nh4: t.soil.nh4.max(0.0),
            no3: t.soil.no3.max(0.0),
        }
    }
}

/// The film's and the top layer's N during the day.
struct Pools {
    soil: TopLayerN,
    urea: f64,
    nh4: f64,
    no3: f64,
}

/// The top layer's properties the film uses.
struct FilmConstants {
    /// ppm per kg N/ha in the film (OXFAC).
    oxfac: f64,
    oxlt_cm: f64,
    dlayr1: f64,
    bd1: f64,
    cec1: f64,
    ll1: f64,
    dul1: f64,
    sat1: f64,
    sw1: f64,
}

impl FilmConstants {
    fn new(layers: &SoilLayers, oxlt_cm: f64, sw1: f64) -> FilmConstants {
        let bd1 = layers.bulk_density[0];
        FilmConstants {
            oxfac: 1.0 / (bd1 * oxlt_cm * 1.0e-01),
            oxlt_cm,
            dlayr1: layers.thickness_cm[0],
            bd1,
            cec1: layers.cec_cmol_kg[0],
            ll1: layers.ll[0],
            dul1: layers.dul[0],
            sat1: layers.sat[0],
            sw1,
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Species {
    Urea,
    Nitrate,
    Ammonium,
}

/// DSSAT-CSM EQUIL2 without flood: diffusion of one species between the film (`film`, kg N/ha)
/// and the top layer (`soil`, kg N/ha, which includes the film) over 1/`hours` of a day.
fn equilibrate(c: &FilmConstants, species: Species, hours: u32, film: &mut f64, soil: &mut f64) {
    let dlayr1 = c.dlayr1 - c.oxlt_cm;
    let fac1 = 1.0 / (c.bd1 * 1.0e-01 * dlayr1);
    let mut oxspec = *film;
    let mut sspec = *soil;
    if sspec * (1.0 / (c.bd1 * 1.0e-01 * c.dlayr1)) > oxspec * c.oxfac {
        oxspec = sspec * (1.0 / (c.bd1 * 1.0e-01 * c.dlayr1)) / c.oxfac;
    }
    let (fis, aqdc) = match species {
        Species::Urea | Species::Nitrate => (0.9, 1.8),
        Species::Ammonium => (1.0, 0.8),
    };
    let volsw = dlayr1 * c.sw1 * 1.0e5;
    let volox = c.oxlt_cm * c.sw1 * 1.0e5;
    if oxspec < 1.0e-10 {
        oxspec = 0.0;
    }
    if sspec - oxspec < 0.0 {
        oxspec = sspec.max(0.0);
        sspec = 0.0;
    } else {
        sspec -= oxspec;
    }
    let sppm = sspec * fac1;
    let mut oxsc = if volox > 0.0 {
        oxspec * fis / volox * 1.0e6
    } else {
        0.0
    };
    let mut bps = 1.0;
    let mut soilc = 0.0;
    if species == Species::Ammonium {
        if let Some(s) = ammonium_in_solution(sppm, c.bd1, c.cec1) {
            soilc = s.conc_mg_l;
            bps = s.buffer;
        }
        let ox = ammonium_in_solution(oxspec * c.oxfac, c.bd1, c.cec1);
        oxsc = ox.map_or(0.0, |s| s.conc_mg_l);
        let bpoxl = ox.map_or(amtherm_bp1(c.cec1) + 1.0, |s| s.buffer);
        bps = bpoxl.min(bps);
    }
    let sspp = if sspec * fis < 1.0e-6 {
        0.0
    } else {
        sspec * fis
    };
    if species != Species::Ammonium {
        soilc = if volsw > 0.0 {
            sspp / volsw * 1.0e6
        } else {
            0.0
        };
    }
    let soilc = soilc.max(0.0);
    let delx = dlayr1 * 0.5 - c.oxlt_cm * 0.5;
    let delc = soilc - oxsc;
    let de = aqdc * 1.0e-5 * c.sw1.sqrt() * c.sw1 / bps;
    let mut diffn = if delc.abs() > 1.0e-10 && de.abs() > 1.0e-10 {
        delc / delx * de * 360.0 * 24.0 / hours as f64
    } else {
        0.0
    };
    if diffn < 1.0e-10 {
        if diffn + oxspec < 1.0e-6 {
            diffn = -oxspec;
        }
    } else if diffn > sspec {
        diffn = sspec;
    }
    sspec -= diffn;
    if -sspec > 1.0e-10 {
        sspec = 0.0;
    }
    oxspec += diffn;
    if -oxspec > 1.0e-10 {
        oxspec = 0.0;
    }
    *film = oxspec;
    *soil = sspec + oxspec;
}

/// AMTHERM's ammonium in solution: concentration (mg/L) and buffer power.
#[derive(Clone, Copy)]
struct InSolution {
    conc_mg_l: f64,
    buffer: f64,
}

/// DSSAT-CSM AMTHERM: the NH4 in solution of `ppm` of exchangeable ammonium (`None` when there
/// is none, where AMTHERM leaves the soil's buffer power as it was).
fn ammonium_in_solution(ppm: f64, bd: f64, cec: f64) -> Option<InSolution> {
    let effc = (0.225 * cec.powf(0.65)).min(4.0);
    let b = (4.1 - effc).max(0.001);
    let conc = ppm / 14.0 * bd;
    // AMTHERM takes anything in (-0.1, 1e-5) as none; below -0.1 its logarithm has no value.
    if conc < 0.00001 {
        return None;
    }
    let soln = (b * conc.ln() - 1.83).exp();
    Some(InSolution {
        conc_mg_l: (soln * 14.0).min(ppm),
        buffer: (conc / soln).max(1.0),
    })
}

/// AMTHERM's BP1, the buffer power at no ammonium.
fn amtherm_bp1(cec: f64) -> f64 {
    30.0 * (1.0 - (-0.065 * cec).exp())
}
