//! CERES-Maize plant nitrogen (DSSAT 4.8 `MZ_GROSUB`, `MZ_NFACTO`, `MZ_NUPTAK`):
//! critical and minimum concentrations, stress factors, demand, and partitioning of uptake.

use crate::inputs::species::Species;

/// Critical tops N concentration, g N/g: TCNP = exp(CTCNP1 - CTCNP2 * XSTAGE) / 100.
pub fn critical_tops_n(species: &Species, xstage: f64) -> f64 {
    (species.ctcnp1 - species.ctcnp2 * xstage).exp() / 100.0
}

/// Minimum tops N concentration before XSTAGE 4, g N/g (held afterwards).
pub fn minimum_tops_n(xstage: f64) -> f64 {
    (1.25 - 0.2 * xstage) / 100.0
}

/// N stress factors (1 = none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NFactors {
    /// NFAC: relative position of TANC between TMNC and TCNP.
    pub nfac: f64,
    /// AGEFAC: on leaf expansion and senescence.
    pub agefac: f64,
    /// NSTRES: on assimilation.
    pub nstres: f64,
    /// NDEF3: on kernel number.
    pub ndef3: f64,
}

impl NFactors {
    pub const NONE: NFactors = NFactors {
        nfac: 1.0,
        agefac: 1.0,
        nstres: 1.0,
        ndef3: 1.0,
    };

    /// CERES-Maize N deficiency factors (MZ_NFACTO).
    pub fn from_concentrations(tanc: f64, tcnp: f64, tmnc: f64) -> NFactors {
        let nfac = (1.0 - (tcnp - tanc) / (tcnp - tmnc)).clamp(0.001, 1.0);
        // AGEFAC = NFAC. (A CERES-Maize port elsewhere uses min(2 NFAC, 1); DSSAT 4.8's daily LAI
        // under N stress, e.g. 1999 without N, follows AGEFAC = NFAC.)
        let agefac = nfac;
        let nstres = if nfac > 0.5 {
            0.4 * nfac + 0.6
        } else {
            1.2 * nfac + 0.2
        };
        let ndef3 = if nfac < 0.8 {
            (0.2 + nfac).min(1.0)
        } else {
            1.0
        };
        NFactors {
            nfac,
            agefac,
            nstres: nstres.min(1.0),
            ndef3,
        }
    }
}

/// N demand of tops and roots, g N/plant/day.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NDemand {
    pub tops_g: f64,
    pub roots_g: f64,
}

impl NDemand {
    /// NDEM = max(0, TNDEM + RNDEM): an N-rich stover (TANC above TCNP) offsets the roots'
    /// demand, as in MZ_NUPTAK, which clips only the sum.
    pub fn total_g(&self) -> f64 {
        (self.tops_g + self.roots_g).max(0.0)
    }
}

/// Inputs of the N demand.
#[derive(Debug, Clone, Copy)]
pub struct DemandInput {
    pub stover_wt_g: f64,
    pub root_wt_g: f64,
    pub tanc: f64,
    pub ranc: f64,
    pub tcnp: f64,
    pub rcnp: f64,
    /// Potential new tops and roots growth, g/plant/day (PDWI, PGRORT).
    pub new_tops_g: f64,
    pub new_roots_g: f64,
    pub xstage: f64,
}

/// Demand to restore critical concentrations plus that of new growth (MZ_NUPTAK).
/// New tops growth carries no demand before XSTAGE 1.2. Each part may be negative (a
/// concentration above critical); only their sum is clipped, in [`NDemand::total_g`].
pub fn n_demand(d: &DemandInput) -> NDemand {
    let new_tops = if d.new_tops_g == 0.0 {
        1.0
    } else {
        d.new_tops_g
    };
    let dng = if d.xstage <= 1.2 {
        0.0
    } else {
        new_tops * d.tcnp
    };
    NDemand {
        tops_g: d.stover_wt_g * (d.tcnp - d.tanc) + dng,
        roots_g: d.root_wt_g * (d.rcnp - d.ranc) + d.new_roots_g * d.rcnp,
    }
}

/// Split today's uptake (g N/plant) between tops and roots in proportion to demand, less the
/// 0.5 %/day root N turnover (g N/plant) shared by the tops fraction `ptf`.
pub fn partition_uptake(demand: &NDemand, uptake_g: f64, root_loss_g: f64, ptf: f64) -> (f64, f64) {
    let total = demand.total_g();
    if total <= 0.0 || uptake_g <= 0.0 {
        return (0.0, 0.0);
    }
    let used = uptake_g.min(total);
    let tops = demand.tops_g / total * used - ptf * root_loss_g;
    let roots = demand.roots_g / total * used - (1.0 - ptf) * root_loss_g;
    (tops, roots)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_n_declines_with_stage() {
        let s = Species::mzcer048();
        assert!((critical_tops_n(&s, 0.0) - 1.52f64.exp() / 100.0).abs() < 1e-12);
        assert!(critical_tops_n(&s, 5.0) < critical_tops_n(&s, 1.0));
        assert!((minimum_tops_n(4.0) - 0.0045).abs() < 1e-12);
    }

    #[test]
    fn n_factors_range() {
        let full = NFactors::from_concentrations(0.04, 0.04, 0.01);
        assert_eq!(full, NFactors::NONE);
        let half = NFactors::from_concentrations(0.025, 0.04, 0.01);
        assert!((half.nfac - 0.5).abs() < 1e-12);
        assert!((half.nstres - 0.8).abs() < 1e-12);
        assert!((half.agefac - 0.5).abs() < 1e-12);
        assert!((half.ndef3 - 0.7).abs() < 1e-12);
        let starved = NFactors::from_concentrations(0.0, 0.04, 0.01);
        assert!(starved.nfac >= 0.001 && starved.nstres < 0.21);
    }

    #[test]
    fn partition_follows_demand() {
        let d = NDemand {
            tops_g: 0.03,
            roots_g: 0.01,
        };
        let (t, r) = partition_uptake(&d, 0.02, 0.0, 0.9);
        assert!((t - 0.015).abs() < 1e-12 && (r - 0.005).abs() < 1e-12);
        assert_eq!(partition_uptake(&d, 0.0, 0.001, 0.9), (0.0, 0.0));
    }

    #[test]
    fn n_rich_stover_offsets_root_demand() {
        // Stover 100 g at 2.0 % N with critical 1.5 %: 0.5 g N above critical; roots 20 g
        // short of critical by 0.2 % (0.04 g) plus 1 g of new roots at 1.06 %.
        let input = DemandInput {
            stover_wt_g: 100.0,
            root_wt_g: 20.0,
            tanc: 0.020,
            ranc: 0.0086,
            tcnp: 0.015,
            rcnp: 0.0106,
            new_tops_g: 2.0,
            new_roots_g: 1.0,
            xstage: 5.0,
        };
        let d = n_demand(&input);
        assert!(
            (d.tops_g - (-0.5 + 2.0 * 0.015)).abs() < 1e-12,
            "{}",
            d.tops_g
        );
        assert!((d.roots_g - (20.0 * 0.002 + 0.0106)).abs() < 1e-12);
        // MZ_NUPTAK clips only the sum: no uptake although the roots are below critical.
        assert_eq!(d.total_g(), 0.0);
        // With a smaller surplus the net demand is positive and the stover's share negative.
        let d = n_demand(&DemandInput {
            tanc: 0.0156,
            ..input
        });
        let total = d.total_g();
        assert!(total > 0.0 && d.tops_g < 0.0);
        let (tops, roots) = partition_uptake(&d, total, 0.0, 0.9);
        assert!((tops + roots - total).abs() < 1e-12 && tops < 0.0);
    }
}
