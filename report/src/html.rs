//! The report page: one HTML file with the figures embedded (PNG as data URIs, so the file alone
//! can be sent; each links to its SVG beside it in `figures/`), the case parameters, the
//! validation tables and the run statistics.

use crate::convergence;
use crate::findings;
use crate::format::{base64, escape, extremes, num, table, volume_text};
use crate::study::{Contents, FigureOut, RunRow, Study, StudyCase, ValidationRow, WaveSpeedRow};
use crate::table::{ReportError, Table};
use pipeline::case::{
    Case, Derived, GeometryKind, Signal, Start, VelocityProfile, WallStart, Windkessel,
};
use std::fmt::Write;
use std::path::Path;

/// Per simulation, from its `log.parquet` (and the mesh report for the mesh's size).
pub fn run_statistics(study: &Study, out: &mut Contents) -> Result<(), ReportError> {
    use pipeline::tables::log;
    for c in &study.cases {
        let mesh = mesh_summary(study, &c.case);
        for (name, sim) in &c.case.simulation {
            let path = study.simulation_dir(&c.case, name).join(log::PATH);
            let cols = [
                log::STEP,
                log::TIME,
                log::NONLINEAR_ITERATIONS,
                log::LINEAR_ITERATIONS,
                log::ASSEMBLY_SECONDS,
                log::SOLVE_SECONDS,
                log::INFLOW,
                log::NET_OUTFLOW,
            ];
            let Some(t) = Table::read(&path, &cols)? else {
                out.missing.push(format!(
                    "run statistics, {} {name}: {} missing",
                    c.case.name,
                    path.display()
                ));
                continue;
            };
            let sum = |c: &str| -> Result<f64, ReportError> { Ok(t.f64(c)?.iter().sum()) };
            let max_abs = |v: Vec<f64>| v.iter().map(|x| x.abs()).fold(0.0f64, f64::max);
            let inflow = max_abs(t.f64(log::INFLOW)?);
            let defect = max_abs(t.f64(log::NET_OUTFLOW)?);
            // Every run logs the Jacobian and the interface iterations; they say something only
            // where the wall moves.
            let flexible = if sim.wall.elastic().is_some() && t.has(log::MIN_JACOBIAN) {
                let j = t
                    .f64(log::MIN_JACOBIAN)?
                    .into_iter()
                    .fold(f64::INFINITY, f64::min);
                let mut s = format!("min Jacobian {j:.3}");
                if t.has(log::INTERFACE_ITERATIONS) {
                    let _ = write!(
                        s,
                        ", {} interface iterations",
                        sum(log::INTERFACE_ITERATIONS)?
                    );
                }
                Some(s)
            } else {
                None
            };
            let lumen_volume = if t.has(log::LUMEN_VOLUME) {
                extremes(&t.f64(log::LUMEN_VOLUME)?)
            } else {
                None
            };
            let linear_solvers = if t.has(log::LINEAR_SOLVER) {
                first_seen(t.str(log::LINEAR_SOLVER)?)
            } else {
                Vec::new()
            };
            out.runs.push(RunRow {
                case: c.case.name.clone(),
                name: name.clone(),
                simulation: format!("{} {name}", c.case.name),
                mesh: mesh.clone(),
                steps: t.len(),
                end_time: t.f64(log::TIME)?.into_iter().fold(0.0, f64::max),
                nonlinear_iterations: sum(log::NONLINEAR_ITERATIONS)?,
                linear_iterations: sum(log::LINEAR_ITERATIONS)?,
                assembly_seconds: sum(log::ASSEMBLY_SECONDS)?,
                solve_seconds: sum(log::SOLVE_SECONDS)?,
                mass_defect: if inflow > 0.0 {
                    defect / inflow
                } else {
                    f64::NAN
                },
                linear_solvers,
                lumen_volume,
                flexible,
            });
        }
    }
    Ok(())
}

/// The distinct values in the order they first appear.
fn first_seen(values: Vec<String>) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    for v in values {
        if !seen.contains(&v) {
            seen.push(v);
        }
    }
    seen
}

/// "n nodes, fluid k tets, wall m tets" from `mesh_report.json`, or "—".
fn mesh_summary(study: &Study, case: &Case) -> String {
    let path = study.mesh_dir(case).join("mesh_report.json");
    let Some(v) = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    else {
        return "—".into();
    };
    let mut s = format!("{} nodes", v["nodes"].as_u64().unwrap_or(0));
    if let Some(regions) = v["regions"].as_array() {
        for r in regions {
            let _ = write!(
                s,
                ", {} {} tets",
                r["name"].as_str().unwrap_or("?"),
                r["tets"].as_u64().unwrap_or(0)
            );
        }
    }
    s
}

fn signal(s: &Signal, unit: &str) -> String {
    match s {
        Signal::Constant(v) => format!("{} {unit}", num(*v)),
        Signal::Waveform(w) => format!(
            "{} × w(t) {} {} {unit}, w = {}",
            num(w.scale),
            if w.offset < 0.0 { "−" } else { "+" },
            num(w.offset.abs()),
            w.waveform.display()
        ),
    }
}

fn profile_name(p: VelocityProfile) -> &'static str {
    match p {
        VelocityProfile::Parabolic => "parabolic",
        VelocityProfile::Womersley => "Womersley",
        VelocityProfile::Plug => "plug",
    }
}

/// The parameters of a case, as the solver understands them (defaults filled in): the file,
/// then the rows of each table of it.
fn parameters(c: &StudyCase, runs: &[RunRow]) -> Vec<(String, String)> {
    let case = &c.case;
    let mut rows: Vec<(String, String)> = vec![("case file".into(), c.file.display().to_string())];
    geometry_parameters(case, &mut rows);
    mesh_parameters(case, &mut rows);
    fluid_parameters(case, &mut rows);
    for (name, s) in &case.simulation {
        let ran = runs
            .iter()
            .find(|r| r.case == case.name && &r.name == name)
            .map(|r| r.linear_solvers.as_slice());
        let case_dir = c.file.parent().unwrap_or(Path::new(""));
        let windkessels = analytic::windkessel::case_outlets(case, name, case_dir);
        simulation_parameters(case, name, s, ran, windkessels, &mut rows);
    }
    rows
}

/// The geometry's kind and dimensions, a row each.
fn geometry_parameters(case: &Case, rows: &mut Vec<(String, String)>) {
    let mut push = |k: &str, v: String| rows.push((k.to_string(), v));
    match case.geometry_kind() {
        GeometryKind::Tube(t) => {
            push("geometry", "straight tube".into());
            push("diameter D [m]", num(t.diameter));
            push("length [m]", num(t.length));
            push("wall thickness [m]", num(t.wall_thickness));
        }
        GeometryKind::Carotid(g) => {
            push("geometry", "carotid bifurcation (lengths × D)".into());
            for (k, v) in [
                ("CCA diameter D [m]", g.cca_diameter),
                ("ICA diameter", g.ica_diameter),
                ("ECA diameter", g.eca_diameter),
                ("sinus diameter", g.sinus_diameter),
                ("sinus position", g.sinus_position),
                ("sinus taper", g.sinus_taper),
                ("ICA angle [°]", g.ica_angle),
                ("ECA angle [°]", g.eca_angle),
                ("CCA length", g.cca_length),
                ("ICA length", g.ica_length),
                ("ECA length", g.eca_length),
                ("apex radius", g.apex_radius),
                ("bend radius", g.bend_radius),
                ("wall thickness / diameter", g.wall_thickness_ratio),
            ] {
                push(k, num(v));
            }
        }
        GeometryKind::Surface(s) => {
            push("geometry", format!("lumen surface {}", s.file.display()));
            push(
                "outlets",
                s.outlets.keys().cloned().collect::<Vec<_>>().join(", "),
            );
            match (s.wall_thickness, s.wall_thickness_ratio) {
                (Some(h), _) => push("wall thickness [m]", num(h)),
                (_, Some(r)) => push("wall thickness / diameter", num(r)),
                _ => {}
            }
        }
    }
}

/// The mesh profile and the sizes that override it, in one row.
fn mesh_parameters(case: &Case, rows: &mut Vec<(String, String)>) {
    let mut push = |k: &str, v: String| rows.push((k.to_string(), v));
    let m = &case.mesh;
    push(
        "mesh",
        format!(
            "profile {} (case default){}{}{}{}{}",
            m.profile.name(),
            m.size.map(|v| format!(", size {v} D")).unwrap_or_default(),
            m.apex_size
                .map(|v| format!(", apex {v} D"))
                .unwrap_or_default(),
            m.sinus_size
                .map(|v| format!(", sinus {v} D"))
                .unwrap_or_default(),
            m.lumen_size
                .map(|v| format!(", lumen {v} D"))
                .unwrap_or_default(),
            m.stokes_layer
                .as_ref()
                .map(|l| format!(
                    ", lumen {} elements across the Stokes layer of {}'s flow",
                    l.elements, l.simulation
                ))
                .unwrap_or_default()
        ),
    );
}

/// The fluid's density and viscosity, in one row if the case has a fluid.
fn fluid_parameters(case: &Case, rows: &mut Vec<(String, String)>) {
    let mut push = |k: &str, v: String| rows.push((k.to_string(), v));
    if let Some(f) = &case.fluid {
        push(
            "fluid",
            format!(
                "ρ = {} kg/m³, μ = {} Pa·s",
                num(f.density),
                num(f.viscosity)
            ),
        );
    }
}

/// A simulation's rows: its wall, time stepping (and start), solver, and each opening.
fn simulation_parameters(
    case: &Case,
    name: &str,
    s: &pipeline::case::Simulation,
    ran: Option<&[String]>,
    windkessels: Result<Vec<(String, Windkessel, Option<String>)>, String>,
    rows: &mut Vec<(String, String)>,
) {
    let mut push = |k: &str, v: String| rows.push((k.to_string(), v));
    let p = format!("simulation {name}");
    push(&format!("{p}: wall"), wall_text(case, s));
    push(
        &format!("{p}: time"),
        match &s.time {
            None => "steady".into(),
            Some(t) => format!(
                "Δt = {} s, end = {} s, ρ∞ = {}",
                num(t.dt),
                num(t.end),
                t.rho_inf
            ),
        },
    );
    if s.time.is_some() {
        push(
            &format!("{p}: start"),
            match &s.start {
                Start::Rest => "at rest".into(),
                Start::Steady => "the steady flow at t = 0".into(),
                Start::From(f) => format!(
                    "{}'s state at t = {} s{}",
                    f.from,
                    num(f.time),
                    match f.wall {
                        WallStart::Rest => "",
                        WallStart::Loaded => ", the wall loaded by the 0D model's root pressure there with the artery's compliance (the solve's log gives C_a, the load and the capacitors)",
                    }
                ),
            },
        );
    }
    push(&format!("{p}: solver"), solver_text(&s.solver, ran));
    for (opening, bc) in &s.boundary {
        let windkessel = match (&bc.windkessel, &windkessels) {
            (None, _) => None,
            (Some(_), Ok(w)) => w
                .iter()
                .find(|(o, ..)| o == opening)
                .map(|(_, w, rule)| Ok((w, rule))),
            (Some(_), Err(e)) => Some(Err(e)),
        };
        push(
            &format!("{p}: {opening}"),
            boundary_text(bc, case.resistance(s, opening, bc), windkessel),
        );
    }
}

/// "rigid", or the elastic wall's material, ends, outer pressure and support (with the rule
/// it was derived by, if any).
fn wall_text(case: &Case, s: &pipeline::case::Simulation) -> String {
    match s.wall.elastic() {
        None => "rigid".to_string(),
        Some(w) => format!(
            "elastic: E = {:.3e} Pa, ν = {}, ρ_s = {} kg/m³, ends {:?}{}{}",
            w.youngs_modulus,
            w.poisson_ratio,
            w.density,
            w.ends,
            if w.external_pressure != 0.0 {
                format!(", outer pressure {} Pa", w.external_pressure)
            } else {
                String::new()
            },
            match case.support_stiffness(w) {
                Derived { value: 0.0, .. } => String::new(),
                Derived { value, rule: None } => format!(", tissue support {value:.3e} Pa/m"),
                Derived {
                    value,
                    rule: Some(rule),
                } => format!(", tissue support {value:.3e} Pa/m ({rule})"),
            }
        )
        .replace("Clamped", "clamped")
        .replace("Sliding", "sliding"),
    }
}

/// The linear method and the solvers' tolerances and options. The method is the one the run's
/// log says it ran on (`ran`, the solver may replace the case's choice, `strategy::choose`),
/// with the case's setting beside it when they differ.
fn solver_text(v: &pipeline::case::SolverSettings, ran: Option<&[String]>) -> String {
    let set = v.linear.name();
    let linear = match ran {
        Some(r) if !r.is_empty() && r.iter().any(|m| m != set) => {
            format!("ran on {} (case setting: {set})", r.join(", "))
        }
        _ => set.to_string(),
    };
    format!(
        "{linear}, linear tol. {:e}, nonlinear tol. {:e} (≤ {} iterations), Newton {}, stabilisation {}",
        v.linear_tolerance,
        v.nonlinear_tolerance,
        v.max_nonlinear,
        v.newton,
        v.stabilisation.name()
    )
}

/// What is imposed on an opening: velocity (profile, flow), pressure (profile, the resistance
/// `resistance` resolves to), a Windkessel (the elements `windkessel` resolves to, with the
/// rule they came from or why the tuning failed), or nothing.
fn boundary_text(
    bc: &pipeline::case::BoundaryCondition,
    resistance: Option<Derived>,
    windkessel: Option<Result<(&Windkessel, &Option<String>), &String>>,
) -> String {
    let profile = bc
        .profile
        .map(|v| format!(", {} profile", profile_name(v)))
        .unwrap_or_default();
    match windkessel {
        Some(Ok((w, rule))) => {
            return format!(
                "Windkessel (RCR): R_p {:.3e} Pa·s/m³, C {:.3e} m³/Pa, R_d {:.3e} Pa·s/m³, P_d {} Pa{profile}{}",
                w.proximal_resistance,
                w.capacitance,
                w.distal_resistance,
                num(w.distal_pressure),
                rule.as_ref().map(|r| format!(" ({r})")).unwrap_or_default(),
            )
        }
        Some(Err(e)) => return format!("Windkessel (RCR), tuned in the 0D model{profile}: {e}"),
        None => {}
    }
    match (&bc.velocity, &bc.pressure) {
        (Some(vel), _) => format!(
            "velocity, {} profile, flow {}",
            profile_name(vel.profile),
            signal(&vel.flow, "m³/s")
        ),
        (None, Some(pr)) => format!(
            "pressure {}{}{}",
            signal(pr, "Pa"),
            bc.profile
                .map(|v| format!(", {} profile", profile_name(v)))
                .unwrap_or_default(),
            match resistance {
                None => String::new(),
                Some(Derived { value, rule: None }) => {
                    format!(", through a resistance of {value:.3e} Pa·s/m³")
                }
                Some(Derived {
                    value,
                    rule: Some(rule),
                }) => format!(", through a resistance of {value:.3e} Pa·s/m³ ({rule})"),
            }
        ),
        _ => "traction-free".into(),
    }
}

const STYLE: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1200px;margin:2em auto;\
padding:0 1em;color:#222}h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}td,th{border:1px solid #ccc;\
padding:.25em .6em;text-align:left}th{background:#f3f3f3}td.n{text-align:right;\
font-variant-numeric:tabular-nums}figure{margin:1.5em 0}figure img{max-width:100%;\
border:1px solid #eee}figcaption{font-size:.9em;color:#444}.missing{color:#8a4b00}\
.broken{color:#b00;font-weight:bold}";

/// Marks the page with how many images decoded (`<html data-images="k/n">`) and flags any
/// that did not, so a broken figure is visible to a reader and checkable by a headless browser.
/// An image with surface views (`data-views="x,y,w,h;…"`, pixels) is drawn to a canvas and
/// each view's share of pixels that are not the white background (a channel below 250) is
/// written on its figure: `<figure data-coverage="0.412 0.398 …">`.
const IMAGE_CHECK: &str = "function cover(im,views){var out=[];try{var c=document.createElement(\
'canvas');c.width=im.naturalWidth;c.height=im.naturalHeight;var g=c.getContext('2d');\
g.drawImage(im,0,0);views.split(';').forEach(function(r){var q=r.split(',').map(Number),\
d=g.getImageData(q[0],q[1],q[2],q[3]).data,n=0;for(var j=0;j<d.length;j+=4){if(d[j]<250||\
d[j+1]<250||d[j+2]<250){n++}}out.push((n/(q[2]*q[3])).toFixed(3))})}catch(e){out=['error']}\
im.parentNode.setAttribute('data-coverage',out.join(' '))}\
window.addEventListener('load',function(){var m=document.images,\
k=0;for(var i=0;i<m.length;i++){if(m[i].complete&&m[i].naturalWidth>0){k++;\
var v=m[i].getAttribute('data-views');if(v){cover(m[i],v)}}else{\
m[i].insertAdjacentHTML('afterend','<p class=\"broken\">This figure did not load.</p>')}}\
document.documentElement.setAttribute('data-images',k+'/'+m.length)});";

fn figure(out: &mut String, f: &FigureOut) -> Result<(), ReportError> {
    let png = std::fs::read(&f.png).map_err(|e| ReportError::file(&f.png, e))?;
    let svg = f
        .svg
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "<figure id=\"{id}\"><img src=\"data:image/png;base64,{data}\" alt=\"{title}\"{views}>\
         <figcaption><b>{title}.</b> {caption} <a href=\"figures/{svg}\">SVG</a></figcaption>\
         </figure>",
        id = escape(&f.name),
        data = base64(&png),
        title = escape(&f.title),
        caption = escape(&f.caption),
        svg = escape(&svg),
        views = if f.views.is_empty() {
            String::new()
        } else {
            let rects: Vec<String> = f
                .views
                .iter()
                .map(|r| format!("{},{},{},{}", r[0], r[1], r[2], r[3]))
                .collect();
            format!(" data-views=\"{}\"", rects.join(";"))
        },
    );
    Ok(())
}

/// The page, as a study reads: a heading, the findings (the transient runs compared at the
/// sites and sections, with their periodicity), the figures and what was left out of them, the
/// validation (its figures and tables), then the case parameters and the run statistics.
pub fn page(study: &Study, c: &Contents) -> Result<String, ReportError> {
    let mut s = String::new();
    heading(&mut s, study);
    findings::section(&mut s, &c.findings);
    convergence::section(&mut s, study)?;
    figures(&mut s, c)?;
    left_out(&mut s, &c.missing);
    validation(&mut s, c)?;
    case_parameters(&mut s, study, &c.runs);
    run_table(&mut s, &c.runs);
    s.push_str("</body></html>\n");
    Ok(s)
}

/// The document's head, the page's title and where its outputs were read from.
fn heading(s: &mut String, study: &Study) {
    let names: Vec<&str> = study.cases.iter().map(|c| c.case.name.as_str()).collect();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>Carotid FSI study: {cases} ({profile})</title><style>{STYLE}</style>\
         <script>{IMAGE_CHECK}</script></head><body>\n\
         <h1>Carotid FSI study: {cases}, {profile} meshes</h1>\n\
         <p>Figures echo Kang et al.'s; every figure is also in <code>figures/</code> as SVG. \
         Outputs read from <code>{out}</code>.</p>\n",
        cases = escape(&names.join(", ")),
        profile = escape(&study.profile),
        out = escape(&study.out.display().to_string()),
    );
}

/// The figures left out or drawn in part, and the file each missed; nothing if none.
fn left_out(s: &mut String, missing: &[String]) {
    if !missing.is_empty() {
        s.push_str("<h2>Left out</h2>\n<ul class=\"missing\">\n");
        for m in missing {
            let _ = writeln!(s, "<li>{}</li>", escape(m));
        }
        s.push_str("</ul>\n");
    }
}

/// A table of each case's parameters.
fn case_parameters(s: &mut String, study: &Study, runs: &[RunRow]) {
    s.push_str("<h2 id=\"parameters\">Case parameters</h2>\n");
    for case in &study.cases {
        let _ = writeln!(s, "<h3>{}</h3>", escape(&case.case.name));
        let rows: Vec<Vec<String>> = parameters(case, runs)
            .into_iter()
            .map(|(k, v)| vec![k, v])
            .collect();
        table(s, &["parameter", "value"], &rows, 2);
    }
}

/// The validation figures, the wave speed by station, and the measured against analytic values.
fn validation(s: &mut String, c: &Contents) -> Result<(), ReportError> {
    s.push_str("<h2>Validation</h2>\n");
    for f in c
        .figures
        .iter()
        .filter(|f| f.name.starts_with("validation_"))
    {
        figure(s, f)?;
    }
    wave_speed_table(s, &c.wave_speeds);
    validation_table(s, &c.validation);
    Ok(())
}

/// The wave-speed rows, a table under its heading; nothing without any.
fn wave_speed_table(s: &mut String, wave_speeds: &[WaveSpeedRow]) {
    if !wave_speeds.is_empty() {
        s.push_str("<h3>Wave speed by station</h3>\n");
        let rows: Vec<Vec<String>> = wave_speeds
            .iter()
            .map(|r| {
                vec![
                    r.simulation.clone(),
                    r.station.clone(),
                    num(r.z),
                    num(r.arrival_time),
                    num(r.reference_arrival_time),
                    num(r.speed),
                    num(r.reference_speed),
                ]
            })
            .collect();
        table(
            s,
            &[
                "simulation",
                "station",
                "z [m]",
                "arrival [s]",
                "reference arrival [s]",
                "speed [m/s]",
                "reference speed [m/s]",
            ],
            &rows,
            2,
        );
    }
}

/// The measured against analytic values, relative errors as percentages.
fn validation_table(s: &mut String, validation: &[ValidationRow]) {
    if validation.is_empty() {
        s.push_str("<p>No validation measurements.</p>\n");
    } else {
        s.push_str("<h3>Measured against analytic</h3>\n");
        let rows: Vec<Vec<String>> = validation
            .iter()
            .map(|r| {
                vec![
                    r.source.clone(),
                    r.quantity.clone(),
                    num(r.measured),
                    num(r.analytic),
                    if r.relative_error.is_finite() {
                        format!("{:+.2}%", 100.0 * r.relative_error)
                    } else {
                        "—".into()
                    },
                ]
            })
            .collect();
        table(
            s,
            &[
                "simulation",
                "quantity",
                "measured",
                "analytic",
                "relative error",
            ],
            &rows,
            2,
        );
    }
}

/// Every figure but the validation's.
fn figures(s: &mut String, c: &Contents) -> Result<(), ReportError> {
    s.push_str("<h2>Figures</h2>\n");
    for f in c
        .figures
        .iter()
        .filter(|f| !f.name.starts_with("validation_"))
    {
        figure(s, f)?;
    }
    Ok(())
}

/// The run statistics, a row per simulation with a log.
fn run_table(s: &mut String, runs: &[RunRow]) {
    s.push_str("<h2 id=\"run-statistics\">Run statistics</h2>\n");
    if runs.is_empty() {
        s.push_str("<p>No solver logs.</p>\n");
    } else {
        let rows: Vec<Vec<String>> = runs
            .iter()
            .map(|r| {
                vec![
                    r.simulation.clone(),
                    r.mesh.clone(),
                    if r.linear_solvers.is_empty() {
                        "—".into()
                    } else {
                        r.linear_solvers.join(", ")
                    },
                    r.lumen_volume
                        .map(volume_text)
                        .unwrap_or_else(|| "—".into()),
                    r.flexible.clone().unwrap_or_else(|| "—".into()),
                    r.steps.to_string(),
                    num(r.end_time),
                    format!("{}", r.nonlinear_iterations),
                    format!("{}", r.linear_iterations),
                    format!("{:.1}", r.assembly_seconds),
                    format!("{:.1}", r.solve_seconds),
                    num(r.mass_defect),
                ]
            })
            .collect();
        table(
            s,
            &[
                "simulation",
                "mesh",
                "linear solver (log)",
                "lumen volume",
                "wall",
                "steps",
                "end [s]",
                "nonlinear it.",
                "linear it.",
                "assembly [s]",
                "solve [s]",
                "max |net outflow| / max |inflow|",
            ],
            &rows,
            5,
        );
    }
}
