use clusterflex_structure::*;
fn main() {
    let text = std::fs::read_to_string("examples/rv1.toml").unwrap();
    let v = clusterflex_model::parse_vehicle(&text, "rv1.toml").unwrap();
    let mp = clusterflex_model::mass_properties(&v);
    println!(
        "mass {:.3} cg {:.4} I {:.6e}",
        mp.mass, mp.cg_core_x, mp.pitch_inertia
    );
    for kind in [BeamModelKind::Multi, BeamModelKind::Single] {
        for conn in [
            clusterflex_model::ConnectionKind::Rigid,
            clusterflex_model::ConnectionKind::Elastic,
        ] {
            let mut o = StructureOptions::frozen(&v, kind);
            o.connection = Some(conn);
            let t = std::time::Instant::now();
            let m = build_structure(&v, &o).unwrap();
            let b = free_free_modes(&v, &m, 8).unwrap();
            let mut vv = v.clone();
            vv.mesh.elements_per_metre = 20.0;
            let t2 = std::time::Instant::now();
            let mm = build_structure(&vv, &o).unwrap();
            let t3 = t2.elapsed();
            let bb = free_free_modes(&vv, &mm, 30).unwrap();
            println!(
                "fine build {:?} total {:?} n {}",
                t3,
                t2.elapsed(),
                bb.modes.len()
            );
            println!(
                "{kind:?} {conn:?} n_dof {} t {:?} mass {:.3} cg {:.4} I {:.6e}",
                m.n_dof,
                t.elapsed(),
                b.rigid.mass,
                b.rigid.cg_core_x,
                b.rigid.pitch_inertia
            );
            for md in &b.modes {
                println!(
                    "  {:.4} Hz  {:?} {}",
                    md.frequency_hz,
                    md.energy_share
                        .iter()
                        .map(|e| (e * 100.0).round() / 100.0)
                        .collect::<Vec<_>>(),
                    md.character
                );
            }
        }
    }
}
