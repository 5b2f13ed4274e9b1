//! `--shard i/n`: the share of an experiment's units one machine runs (Slurm job arrays,
//! any batch scheduler). A training and every evaluation of its policy stay on one shard;
//! groups go to the least-loaded shard, largest first, so every shard gets a similar cost
//! and the same plan always splits the same way.

use super::units::Unit;
use anyhow::{bail, Result};
use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based, as `--shard 1/4` .. `--shard 4/4` (and `$SLURM_ARRAY_TASK_ID` from 1).
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    pub fn label(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text:?}: expected I/N with 1 <= I <= N, e.g. 2/8");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The units of `shard`, in plan order.
pub fn select(units: &[Unit], shard: Shard) -> Result<Vec<Unit>> {
    if shard.count == 1 {
        return Ok(units.to_vec());
    }
    let mut cost: BTreeMap<&str, f64> = BTreeMap::new();
    for u in units {
        *cost.entry(u.group.as_str()).or_default() += u.cost;
    }
    if cost.len() < shard.count {
        bail!(
            "--shard {}/{}: the experiment has only {} independent groups of units",
            shard.index,
            shard.count,
            cost.len()
        );
    }
    let mut groups: Vec<(&str, f64)> = cost.into_iter().collect();
    // largest first; ties by name, so the split is the same everywhere
    groups.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(b.0)));
    let mut load = vec![0.0f64; shard.count];
    let mut owner: BTreeMap<&str, usize> = BTreeMap::new();
    for (g, c) in groups {
        let (k, _) = load
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(&b.0)))
            .expect("count >= 1");
        load[k] += c;
        owner.insert(g, k + 1);
    }
    Ok(units
        .iter()
        .filter(|u| owner[u.group.as_str()] == shard.index)
        .cloned()
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::units::{UnitKind, UnitRequest};

    fn unit(id: &str, group: &str, cost: f64) -> Unit {
        Unit {
            id: id.into(),
            kind: UnitKind::Evaluate,
            request: UnitRequest::Simulate(Default::default()),
            policy: None,
            group: group.into(),
            cost,
        }
    }

    #[test]
    fn shards_partition_the_units_and_keep_groups_together() {
        let units: Vec<Unit> = (0..20)
            .map(|i| unit(&format!("u{i}"), &format!("g{}", i % 7), 1.0 + i as f64))
            .collect();
        let mut seen = Vec::new();
        for i in 1..=3 {
            let part = select(&units, Shard { index: i, count: 3 }).unwrap();
            assert!(!part.is_empty());
            for u in &part {
                for v in &units {
                    if v.group == u.group {
                        assert!(part.contains(v), "group {} split", u.group);
                    }
                }
            }
            seen.extend(part.into_iter().map(|u| u.id));
        }
        seen.sort();
        let mut all: Vec<String> = units.iter().map(|u| u.id.clone()).collect();
        all.sort();
        assert_eq!(seen, all);
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(
            "2/8".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 8 }
        );
        for bad in ["0/2", "3/2", "1-2", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().unwrap_err().contains("I/N"), "{bad}");
        }
        let e = select(&[unit("a", "g", 1.0)], Shard { index: 1, count: 2 }).unwrap_err();
        assert!(e.to_string().contains("only 1"), "{e}");
    }
}
