//! Parsing and validation, by the values parsed and the messages given.

use super::*;

fn parse(text: &str) -> Result<Case, CaseError> {
    Case::parse(text, Path::new("cases/x.toml"), "x")
}

#[test]
fn defaults_fill_the_carotid() {
    let c = parse("[geometry.carotid]\n").unwrap();
    assert_eq!(c.name, "x");
    assert_eq!(c.geometry.carotid, Some(Carotid::default()));
    assert_eq!(c.mesh.profile, Profile::Coarse);
}

#[test]
fn errors_name_the_field_in_one_line() {
    let cases = [
        (
            "[geometry.carotid]\nica_diameter = 1.2\n",
            "geometry.carotid.ica_diameter",
        ),
        (
            "[geometry.carotid]\n[mesh]\nlumen_size = 0.05\n",
            "mesh.lumen_size",
        ),
        (
            "[geometry.carotid]\nwall_thickness_ratio = 0.5\n",
            "geometry.carotid.wall_thickness_ratio",
        ),
        (
            "[geometry.carotid]\nica_angle = 80.0\n",
            "geometry.carotid.ica_angle",
        ),
        (
            "[geometry.carotid]\nica_diamter = 0.7\n",
            "geometry.carotid",
        ),
        (
            "[geometry.tube]\nwall_thickness = 0.01\n",
            "geometry.tube.wall_thickness",
        ),
        (
            "[geometry.tube]\ndiameter = \"big\"\n",
            "geometry.tube.diameter",
        ),
        ("[geometry]\n", "geometry"),
        (
            "[geometry.tube]\n[mesh]\nprofile = \"fine\"\n",
            "mesh.profile",
        ),
    ];
    for (text, expected) in cases {
        let e = parse(text).unwrap_err();
        let line = e.to_string();
        assert!(line.starts_with("cases/x.toml: "), "{line}");
        assert!(line.contains(expected), "{line} should name {expected}");
        assert!(!line.contains('\n'), "{line:?} is not one line");
    }
}

const TUBE_FLOW: &str = "[geometry.tube]\n[fluid]\ndensity = 1000.0\nviscosity = 4e-3\n";

#[test]
fn a_simulation_parses() {
    let c = parse(&format!(
        "{TUBE_FLOW}[simulation.pulse.time]\ndt = 1e-3\nend = 0.1\n\
         [simulation.pulse.boundary.inlet]\nvelocity = {{ profile = \"womersley\", flow = {{ waveform = \"w.txt\", scale = 2e-6 }} }}\n\
         [simulation.pulse.boundary.outlet]\npressure = 0.0\n"
    ))
    .unwrap();
    let s = &c.simulation["pulse"];
    assert_eq!(s.time.unwrap().rho_inf, 0.5);
    assert_eq!(s.start, Start::Rest);
    let v = s.boundary["inlet"].velocity.as_ref().unwrap();
    assert_eq!(v.profile, VelocityProfile::Womersley);
    assert!(matches!(&v.flow, Signal::Waveform(w) if w.scale == 2e-6 && w.offset == 0.0));
    assert_eq!(s.boundary["outlet"].pressure, Some(Signal::Constant(0.0)));
}

/// Simulation `a` checkpoints every 0.1 s to 0.2 s; `s` steps to 0.3 s (its start last).
const STARTED: &str =
    "[simulation.a]\ntime = { dt = 0.01, end = 0.2 }\noutput = { checkpoint_every = 10 }\n\
    [simulation.s]\ntime = { dt = 0.01, end = 0.3 }\n";

#[test]
fn stabilisation_parses() {
    for (name, s) in [
        ("upwind", Stabilisation::Upwind),
        ("supg", Stabilisation::Supg),
        ("none", Stabilisation::Galerkin),
    ] {
        let c = parse(&format!(
            "{TUBE_FLOW}[simulation.s]\nsolver = {{ stabilisation = \"{name}\" }}\n"
        ))
        .unwrap();
        assert_eq!(c.simulation["s"].solver.stabilisation, s);
        assert_eq!(s.name(), name);
    }
    let c = parse(&format!("{TUBE_FLOW}[simulation.s]\n")).unwrap();
    assert_eq!(
        c.simulation["s"].solver.stabilisation,
        Stabilisation::Upwind
    );
}

#[test]
fn a_start_from_a_checkpoint_parses() {
    let c = parse(&format!(
        "{TUBE_FLOW}{STARTED}start = {{ from = \"a\", time = 0.1 }}\n"
    ))
    .unwrap();
    assert_eq!(
        c.simulation["s"].start,
        Start::From(StartFrom {
            from: "a".into(),
            time: 0.1,
            wall: WallStart::Rest,
        })
    );
}

#[test]
fn simulation_errors_name_the_field() {
    let v = |q: f64| format!("velocity = {{ flow = {q} }}");
    let cases = [
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.outlet_ica]\n{}\n", v(1.0)),
            "simulation.s.boundary.outlet_ica",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\npressure = 1.0\n", v(1.0)),
            "simulation.s.boundary.inlet",
        ),
        (
            format!(
                "{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\n[simulation.s.boundary.outlet]\n{}\n",
                v(1.0),
                v(0.9)
            ),
            "simulation.s.boundary",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.time]\ndt = 0.0\nend = 1.0\n"),
            "simulation.s.time.dt",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\nvelocity = {{ profile = \"womersley\", flow = 1.0 }}\n"),
            "simulation.s.boundary.inlet.velocity.profile",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\n{}\nprofile = \"plug\"\n", v(1.0)),
            "simulation.s.boundary.inlet.profile",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nprofile = \"womersley\"\n"),
            "simulation.s.boundary.inlet.profile",
        ),
        (
            "[geometry.tube]\n[simulation.s]\n".to_string(),
            "fluid",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nwall = \"soft\"\n"),
            "simulation.s.wall",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3 }}\n"),
            "simulation.s.wall",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\ntime = {{ dt = 1e-3, end = 1e-2 }}\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.5, density = 1e3 }}\n"),
            "simulation.s.wall.poisson_ratio",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1e3 }}\n"),
            "simulation.s.wall",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nresistance = 1e8\n"),
            "simulation.s.boundary.inlet.resistance",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.inlet]\npressure = 1.0\nprofile = \"plug\"\nresistance = -1.0\n"),
            "simulation.s.boundary.inlet.resistance",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.outlet]\nwindkessel = {{ proximal_resistance = 1e7, capacitance = 1e-9, distal_resistance = 1e8 }}\n"),
            "simulation.s.boundary.outlet.profile",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.outlet]\nprofile = \"parabolic\"\nwindkessel = {{ proximal_resistance = 1e7, capacitance = -1e-9, distal_resistance = 1e8 }}\n"),
            "simulation.s.boundary.outlet.windkessel.capacitance",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.outlet]\npressure = 0.0\nprofile = \"parabolic\"\nwindkessel = {{ proximal_resistance = 1e7, capacitance = 1e-9, distal_resistance = 1e8 }}\n"),
            "simulation.s.boundary.outlet",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.boundary.outlet]\nprofile = \"plug\"\nwindkessel = {{ proximal_resistance = 1e7, capacitance = 1e-9, resistance = 1e8 }}\n"),
            "simulation.s.boundary.outlet",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nstart = \"steady\"\n"),
            "simulation.s.start",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nstart = \"later\"\n"),
            "simulation.s.start",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"b\", time = 0.1 }\n"),
            "simulation.s.start.from",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.15 }\n"),
            "simulation.s.start.time",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.005 }\n"),
            "simulation.s.start.time",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.1, wall = \"loaded\" }\n"),
            "simulation.s.start.wall: \"loaded\": a rigid wall",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.1, wall = \"loaded\" }\nwall = { youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1e3 }\n"),
            "simulation.s.start.wall: \"loaded\": the load is the Windkessels'",
        ),
        (
            format!("{TUBE_FLOW}{}{}", STARTED, "start = { from = \"a\", time = 0.1, wall = \"bent\" }\n"),
            "simulation.s.start",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.time]\ndt = 0.01\nend = 1.0\nperiodic = {{ max_cycles = 3, tolerance = 0.0 }}\n[simulation.s.boundary.inlet]\nvelocity = {{ flow = {{ waveform = \"w.txt\" }} }}\n"),
            "simulation.s.time.periodic.tolerance",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.time]\ndt = 0.01\nend = 1.0\nperiodic = {{ max_cycles = 0 }}\n[simulation.s.boundary.inlet]\nvelocity = {{ flow = {{ waveform = \"w.txt\" }} }}\n"),
            "simulation.s.time.periodic.max_cycles",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s.time]\ndt = 0.01\nend = 1.0\nperiodic = {{ max_cycles = 3 }}\n[simulation.s.boundary.inlet]\n{}\n", v(1.0)),
            "simulation.s.time.periodic: a periodic run needs a waveform",
        ),
        (
            format!("{TUBE_FLOW}[simulation.s]\nsolver = {{ stabilisation = \"sugp\" }}\n"),
            "`upwind`, `supg`",
        ),
    ];
    for (text, expected) in cases {
        let e = parse(&text).unwrap_err();
        let line = e.to_string();
        assert!(line.contains(expected), "{line} should name {expected}");
        assert!(!line.contains('\n'), "{line:?} is not one line");
    }
}

#[test]
fn elastic_wall_parses() {
    let c = parse(&format!(
        "{TUBE_FLOW}[simulation.s]\ntime = {{ dt = 1e-4, end = 1e-2 }}\nwall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1e3, ends = \"sliding\" }}\n"
    ))
    .unwrap();
    let w = c.simulation["s"].wall.elastic().copied().unwrap();
    assert_eq!(
        (w.youngs_modulus, w.poisson_ratio, w.density),
        (1e6, 0.3, 1e3)
    );
    assert_eq!(w.ends, WallEnds::Sliding);
    assert_eq!(w.external_pressure, 0.0);
    let rigid = parse(&format!("{TUBE_FLOW}[simulation.s]\nwall = \"rigid\"\n")).unwrap();
    assert_eq!(rigid.simulation["s"].wall, WallModel::Rigid);
}

#[test]
fn unknown_key_is_named() {
    let e = parse("[geometry.carotid]\nica_diamter = 0.7\n").unwrap_err();
    assert!(e.to_string().contains("ica_diamter"), "{e}");
}

/// A name or value quoted in a message may hold a newline (a TOML `"\n"` escape); the error
/// stays one line, the control character written escaped.
#[test]
fn a_newline_quoted_from_the_file_stays_escaped() {
    let e = parse("name = \"a\\nb\"\n[geometry.carotid]\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "cases/x.toml: name: 'a\\nb' must use only letters, digits, '-' and '_'"
    );
    let e = parse("[geometry.carotid]\n[simulation.\"s\\r\\n\"]\nwall = \"x\\ny\"\n").unwrap_err();
    let m = e.to_string();
    assert!(!m.contains('\n') && !m.contains('\r'), "{m}");
}

/// The carotid's flexible inlet, its resistance and tissue support as rules.
fn derived_carotid(youngs_modulus: f64, resistance: &str, support: &str) -> Case {
    let text = format!(
        "[geometry.carotid]\n[fluid]\ndensity = 1410.0\nviscosity = 2.9e-3\n\
         [simulation.f]\n\
         wall = {{ youngs_modulus = {youngs_modulus:e}, poisson_ratio = 0.49, density = 1000.0, support_stiffness = {support} }}\n\
         time = {{ dt = 0.01, end = 0.02 }}\n\
         boundary.inlet = {{ pressure = 100.0, profile = \"parabolic\", resistance = {resistance} }}\n\
         boundary.outlet_ica = {{ velocity = {{ profile = \"parabolic\", flow = 1e-6 }} }}\n\
         boundary.outlet_eca = {{ velocity = {{ profile = \"parabolic\", flow = 1e-6 }} }}\n"
    );
    parse(&text).unwrap()
}

/// `resistance = "characteristic"` and `support_stiffness = { fraction_of_wall }` give the
/// numbers the carotid case's comments derive by hand (1.29e8 Pa·s/m³ from c ≈ 4.6 m/s; Eh/R²
/// at the CCA, 1.5e7 Pa/m), follow the wall (Z ∝ √E, k_s ∝ E), and leave a number alone.
#[test]
fn derived_values_follow_the_wall() {
    let c = derived_carotid(3e5, "\"characteristic\"", "{ fraction_of_wall = 0.5 }");
    let (sim, inlet) = (&c.simulation["f"], &c.simulation["f"].boundary["inlet"]);
    let z = c.resistance(sim, "inlet", inlet).unwrap();
    assert!((z.value / 1.29e8 - 1.0).abs() < 5e-3, "{z:?}");
    assert!(z.rule.is_some());
    let k = c.support_stiffness(sim.wall.elastic().unwrap());
    assert!((k.value / (0.5 * 3e5 * 0.8e-3 / 0.004f64.powi(2)) - 1.0).abs() < 1e-12);
    assert_eq!(c.derived_values("f").len(), 2);

    let stiff = derived_carotid(1.2e6, "\"characteristic\"", "{ fraction_of_wall = 0.5 }");
    let sim4 = &stiff.simulation["f"];
    let z4 = stiff
        .resistance(sim4, "inlet", &sim4.boundary["inlet"])
        .unwrap();
    assert!((z4.value / z.value - 2.0).abs() < 1e-12, "Z ∝ √E");
    let k4 = stiff.support_stiffness(sim4.wall.elastic().unwrap());
    assert!((k4.value / k.value - 4.0).abs() < 1e-12, "k_s ∝ E");

    let given = derived_carotid(3e5, "1.29e8", "3e6");
    let sim = &given.simulation["f"];
    let r = given
        .resistance(sim, "inlet", &sim.boundary["inlet"])
        .unwrap();
    assert_eq!((r.value, r.rule), (1.29e8, None));
    assert_eq!(
        given.support_stiffness(sim.wall.elastic().unwrap()).value,
        3e6
    );
    assert!(given.derived_values("f").is_empty());
}

#[test]
fn derived_values_refuse_what_they_cannot_derive() {
    let base =
        "[geometry.carotid]\n[fluid]\ndensity = 1410.0\nviscosity = 2.9e-3\n[simulation.f]\n";
    let openings = "boundary.outlet_ica = { velocity = { profile = \"parabolic\", flow = 1e-6 } }\n\
                    boundary.outlet_eca = { velocity = { profile = \"parabolic\", flow = 1e-6 } }\n";
    let wall = "wall = { youngs_modulus = 3e5, poisson_ratio = 0.49, density = 1000.0 }\ntime = { dt = 0.01, end = 0.02 }\n";
    for (text, expected) in [
        (
            format!("{base}{wall}boundary.inlet = {{ pressure = 1.0, profile = \"parabolic\", resistance = \"matched\" }}\n{openings}"),
            "boundary.inlet.resistance",
        ),
        (
            format!("{base}boundary.inlet = {{ pressure = 1.0, profile = \"parabolic\", resistance = \"characteristic\" }}\n{openings}"),
            "boundary.inlet.resistance",
        ),
        (
            format!("{base}wall = {{ youngs_modulus = 3e5, poisson_ratio = 0.49, density = 1000.0, support_stiffness = {{ fraction_of_wall = -1.0 }} }}\ntime = {{ dt = 0.01, end = 0.02 }}\nboundary.inlet = {{ pressure = 1.0 }}\n{openings}"),
            "wall.support_stiffness.fraction_of_wall",
        ),
        (
            format!("{base}wall = {{ youngs_modulus = 3e5, poisson_ratio = 0.49, density = 1000.0, support_stiffness = {{ share = 0.1 }} }}\ntime = {{ dt = 0.01, end = 0.02 }}\nboundary.inlet = {{ pressure = 1.0 }}\n{openings}"),
            "support_stiffness",
        ),
    ] {
        let line = parse(&text).unwrap_err().to_string();
        assert!(line.contains(expected), "{line} should name {expected}");
        assert!(!line.contains('\n'), "{line:?} is not one line");
    }
}

/// `windkessel = { tune = ... }` parses, and what the 0D tuning cannot work from is one line
/// naming the field.
#[test]
fn tuned_windkessels_parse_and_refuse_what_they_cannot_tune() {
    let base =
        "[geometry.carotid]\n[fluid]\ndensity = 1410.0\nviscosity = 2.9e-3\n[simulation.f]\ntime = { dt = 0.01, end = 0.02 }\n";
    let wall = "wall = { youngs_modulus = 3e5, poisson_ratio = 0.49, density = 1000.0 }\n";
    let inlet = "boundary.inlet = { velocity = { profile = \"womersley\", flow = { waveform = \"w.txt\", scale = 3.5e-6 } } }\n";
    let tune = |opening: &str, p: &str, share: f64| {
        format!("boundary.{opening} = {{ profile = \"parabolic\", windkessel = {{ tune = {{ pressure_mmhg = {p}, share = {share} }} }} }}\n")
    };
    // Both outlets tuned: (pressures, share) of the ICA, then of the ECA.
    let both = |ica: (&str, f64), eca: (&str, f64)| {
        format!(
            "{}{}",
            tune("outlet_ica", ica.0, ica.1),
            tune("outlet_eca", eca.0, eca.1)
        )
    };
    let normal = "[80.0, 120.0]";
    let ok = format!(
        "{base}{wall}{inlet}{}",
        both((normal, 0.55), (normal, 0.45))
    );
    let c = parse(&ok).unwrap();
    assert_eq!(
        c.simulation["f"].boundary["outlet_eca"].windkessel,
        Some(WindkesselRule::Tune(WindkesselTune {
            pressure_mmhg: [80.0, 120.0],
            share: 0.45
        }))
    );
    let given = "boundary.outlet_eca = { profile = \"parabolic\", windkessel = { proximal_resistance = 1e8, capacitance = 1e-10, distal_resistance = 1e9 } }\n";
    for (text, expected) in [
        (
            format!("{base}{inlet}{}", both((normal, 0.55), (normal, 0.45))),
            "simulation.f.boundary.outlet_eca.windkessel.tune: the tuning takes R_p",
        ),
        (
            format!("{base}{wall}boundary.inlet = {{ velocity = {{ flow = 3.5e-6 }} }}\n{}", both((normal, 0.55), (normal, 0.45))),
            "inlet's flow",
        ),
        (
            format!("{base}{wall}{inlet}{}{given}", tune("outlet_ica", "[80.0, 120.0]", 0.55)),
            "simulation.f.boundary.outlet_eca: the outlets share one 0D tuning",
        ),
        (
            format!("{base}{wall}{inlet}{}", both((normal, 0.55), (normal, 0.5))),
            "simulation.f.boundary: the tuned outlets' shares",
        ),
        (
            format!("{base}{wall}{inlet}{}", both((normal, 0.55), ("[80.0, 110.0]", 0.45))),
            "outlet_ica.windkessel.tune.pressure_mmhg",
        ),
        (
            format!("{base}{wall}{inlet}{}", both(("[120.0, 80.0]", 0.55), ("[120.0, 80.0]", 0.45))),
            "outlet_eca.windkessel.tune.pressure_mmhg",
        ),
        (
            format!("{base}{wall}{inlet}{}boundary.outlet_eca = {{ profile = \"parabolic\", windkessel = {{ capacitance = 1e-10, tune = {{ pressure_mmhg = [80.0, 120.0], share = 0.45 }} }} }}\n", tune("outlet_ica", "[80.0, 120.0]", 0.55)),
            "outlet_eca.windkessel: either tune",
        ),
        (
            format!("{base}{wall}{inlet}{}boundary.outlet_eca = {{ profile = \"parabolic\", windkessel = {{ capacitance = 1e-10 }} }}\n", tune("outlet_ica", "[80.0, 120.0]", 0.55)),
            "outlet_eca.windkessel: expected proximal_resistance",
        ),
    ] {
        let line = parse(&text).unwrap_err().to_string();
        assert!(line.contains(expected), "{line} should name {expected}");
        assert!(!line.contains('\n'), "{line:?} is not one line");
    }
}

/// A surface case parses with its openings in the case's order (inlet first) and its defaults;
/// each fault is one line naming its field.
/// The README's "Your own artery" case file, in full, is a valid case.
#[test]
fn the_readme_surface_case_parses() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    let section = &readme[readme.find("## Your own artery").expect("the section")..];
    let start = section.find("```toml\n").expect("a case file") + 8;
    let text = &section[start..start + section[start..].find("```").expect("its end")];
    let c = parse(text).unwrap();
    assert_eq!(c.openings(), ["inlet", "eca", "ica"]);
    assert_eq!(c.simulation.len(), 2);
}

#[test]
fn a_surface_case_parses_and_refuses_what_it_cannot_mesh() {
    let base =
        "[geometry.surface]\nfile = \"artery.stl\"\nunit = \"mm\"\ninlet = [0.0, 0.0, 0.0]\n";
    let ok = format!(
        "{base}outlets = {{ lca = [1.0, 0.0, 0.0], branch_2 = [0.0, 1.0, 0.0] }}\nwall_thickness_ratio = 0.1\n"
    );
    let c = parse(&ok).unwrap();
    assert_eq!(c.openings(), ["inlet", "branch_2", "lca"]);
    let s = c.geometry.surface.as_ref().unwrap();
    assert_eq!(s.unit.metres(), 1e-3);
    assert_eq!((s.planarity, s.reach), (0.05, 1.0));
    let plane = format!(
        "{ok}sections = {{ a = {{ origin = [1.0, 2.0, 3.0], normal = [1.0, 0.0, 0.0], radius = 2.0 }} }}\n"
    );
    let c = parse(&plane).unwrap();
    let a = &c.geometry.surface.as_ref().unwrap().sections["a"];
    assert_eq!((a.origin, a.radius), (Some([1.0, 2.0, 3.0]), Some(2.0)));
    let one = "outlets = { a = [1.0, 0.0, 0.0] }\n";
    let cases = [
        (
            format!("{base}{one}"),
            "geometry.surface.wall_thickness: give one of",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nwall_thickness_ratio = 0.1\n"),
            "geometry.surface.wall_thickness: give one of",
        ),
        (
            format!("{base}outlets = {{}}\nwall_thickness = 1e-3\n"),
            "geometry.surface.outlets: expected at least one outlet",
        ),
        (
            format!("{base}outlets = {{ inlet = [1.0, 0.0, 0.0] }}\nwall_thickness = 1e-3\n"),
            "geometry.surface.outlets.inlet",
        ),
        (
            format!("{base}outlets = {{ \"ICA\" = [1.0, 0.0, 0.0] }}\nwall_thickness = 1e-3\n"),
            "geometry.surface.outlets.ICA",
        ),
        (
            format!("{base}outlets = {{ a_ring = [1.0, 0.0, 0.0] }}\nwall_thickness = 1e-3\n"),
            "geometry.surface.outlets.a_ring",
        ),
        (
            format!("{base}{one}wall_thickness_ratio = 0.6\n"),
            "geometry.surface.wall_thickness_ratio",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nplanarity = 0.0\n"),
            "geometry.surface.planarity",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\ncaps = {{ flat = 10.0, rim = 5.0 }}\n"),
            "geometry.surface.caps.rim",
        ),
        (
            format!(
                "{}{one}wall_thickness = 1e-3\n",
                base.replace("artery.stl", "artery.obj")
            ),
            "geometry.surface.file",
        ),
        (
            format!(
                "{}{one}wall_thickness = 1e-3\n",
                base.replace("\"mm\"", "\"inch\"")
            ),
            "geometry.surface.unit",
        ),
        (
            format!("[geometry.tube]\n{base}{one}wall_thickness = 1e-3\n"),
            "found [geometry.tube] and [geometry.surface]",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\n[mesh]\napex_size = 0.1\n"),
            "mesh.apex_size",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nsections = {{ s = {{ centerline = \"b\", distance = 1.0 }} }}\n"),
            "geometry.surface.sections.s.centerline",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nsections = {{ s = {{ centerline = \"a\", origin = [0.0, 0.0, 0.0] }} }}\n"),
            "geometry.surface.sections.s: must be either",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nsections = {{ s = {{ origin = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 0.0] }} }}\n"),
            "geometry.surface.sections.s.normal",
        ),
        (
            format!("{base}{one}wall_thickness = 1e-3\nsections = {{ s = {{ origin = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0], in_plane = [2.0, 0.0, 0.0] }} }}\n"),
            "geometry.surface.sections.s.in_plane",
        ),
    ];
    for (text, expected) in cases {
        let line = parse(&text).unwrap_err().to_string();
        assert!(line.contains(expected), "{line} should contain {expected}");
        assert!(!line.contains('\n'), "{line:?} is not one line");
    }
}
