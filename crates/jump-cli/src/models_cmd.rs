//! `jump models [MODEL...]`: the built-in models (or the given ones, built-in names or model
//! files) with their bodies, muscles and measurement points.

use crate::builtin::{self, BUILTIN};
use anyhow::Result;

/// Print one paragraph per model: the given ones, or every built-in model.
pub fn run(models: &[String]) -> Result<()> {
    let names: Vec<String> = if models.is_empty() {
        BUILTIN.iter().map(|(n, _)| n.to_string()).collect()
    } else {
        models.to_vec()
    };
    for name in &names {
        let loaded = builtin::load(name)?;
        let m = loaded.model;
        let name = if loaded.source.starts_with("builtin:") {
            name.clone()
        } else {
            format!("{} ({})", m.name(), loaded.source)
        };
        let muscles: Vec<String> = m
            .muscles
            .iter()
            .map(|mu| {
                let sliding = mu
                    .nodes
                    .iter()
                    .filter(|n| n.kind == strand_sim::spec::NodeKind::Sliding)
                    .count();
                if sliding > 0 {
                    format!("{} ({} sliding)", mu.name, sliding)
                } else {
                    mu.name.clone()
                }
            })
            .collect();
        outln!("{name}")?;
        outln!(
            "  bodies:   {}",
            m.bodies
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        outln!("  muscles:  {}", muscles.join(", "))?;
        outln!(
            "  measures: {}",
            m.measures
                .iter()
                .map(|x| x.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        let kkt = match strand_sim::KktMethod::for_dofs(m.n_dof()) {
            strand_sim::KktMethod::RangeSpace => "range-space KKT solve",
            strand_sim::KktMethod::SparseLdl => "sparse KKT factorisation",
        };
        outln!(
            "  mass {:.2} kg ({:.2} kg bodies + {:.2} kg strands), {} coordinates ({kkt}), time step {} s",
            strand_sim::observe::total_mass(&m),
            m.total_body_mass(),
            strand_sim::observe::total_mass(&m) - m.total_body_mass(),
            m.n_dof(),
            m.timestep
        )?;
        if !m.spec.poses.is_empty() {
            let poses: Vec<&str> = m.spec.poses.keys().map(|k| k.as_str()).collect();
            outln!("  poses:    {}", poses.join(", "))?;
        }
        if m.spec.standing {
            outln!("  standing: its feet stay on the ground until the takeoff (a lift-off while sinking is a fall)")?;
        }
        if let Some(c) = &m.spec.curriculum {
            outln!(
                "  curriculum: from the pose \"{}\" through {} stages (jump optimize runs it; --no-curriculum: one search)",
                c.pose,
                c.stages.len()
            )?;
        }
    }
    Ok(())
}
