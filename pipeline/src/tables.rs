//! The Parquet tables the stages hand on, one module per table: its file name, its path in a
//! simulation's folder, and the names of its columns in the order they are written. The stage
//! that writes a table and every one that reads it use these constants, so a column cannot be
//! renamed on one side only. Their meaning: docs/solve.md (the solver's tables) and
//! docs/extract.md (the extraction's).

/// One module per table: `FILE`, `PATH` (`FILE` in `$dir`), a constant per column and
/// `COLUMNS`, all of them in the writer's order; then any further items (names of rows).
macro_rules! table {
    ($(#[$doc:meta])* $table:ident in $dir:literal: $file:literal {
        $($column:ident = $name:literal,)*
    } $($extra:item)*) => {
        $(#[$doc])*
        pub mod $table {
            /// The table's file name in its stage's folder.
            pub const FILE: &str = $file;
            /// The table's path relative to the simulation's folder.
            pub const PATH: &str = concat!($dir, $file);
            $(
                #[doc = concat!("Column `", $name, "`.")]
                pub const $column: &str = $name;
            )*
            /// Every column, in the order the table is written.
            pub const COLUMNS: &[&str] = &[$($column),*];
            $($extra)*
        }
    };
}

/// The folder of the extraction's tables, in the simulation's folder.
pub const EXTRACT_DIR: &str = "extract";

table! {
    /// The solver's log, a row per time step (or one for a steady solve).
    log in "": "log.parquet" {
        STEP = "step",
        TIME = "time",
        NONLINEAR_ITERATIONS = "nonlinear_iterations",
        LINEAR_ITERATIONS = "linear_iterations",
        FIRST_RESIDUAL = "first_residual",
        RESIDUAL = "residual",
        ASSEMBLY_SECONDS = "assembly_seconds",
        SOLVE_SECONDS = "solve_seconds",
        INFLOW = "inflow",
        NET_OUTFLOW = "net_outflow",
        MIN_JACOBIAN = "min_jacobian",
        MIN_JACOBIAN_CELL = "min_jacobian_cell",
        LUMEN_VOLUME = "lumen_volume",
        INTERFACE_ITERATIONS = "interface_iterations",
        MESH_LINEAR_ITERATIONS = "mesh_linear_iterations",
        LINEAR_SOLVER = "linear_solver",
    }
}

table! {
    /// The solve stage's periodicity checks of a `time.periodic` run: at the end of each of
    /// its cycles from the second, a row per watched quantity (the sites' axial WSS, the
    /// inflow, a moving wall's lumen volume) comparing that cycle with the one before.
    periodicity in "": "periodicity.parquet" {
        CYCLE = "cycle",
        TIME = "time",
        QUANTITY = "quantity",
        CHANGE = "change",
        SCALE = "scale",
        RELATIVE = "relative",
    }
    /// The row of the inflow.
    pub const INFLOW: &str = "inflow";
    /// The row of the lumen volume.
    pub const LUMEN_VOLUME: &str = "lumen_volume";
}

table! {
    /// The solver's nonlinear iterations, a row per iteration of each step.
    iterations in "": "iterations.parquet" {
        STEP = "step",
        ITERATION = "iteration",
        RESIDUAL = "residual",
        LINEAR_ITERATIONS = "linear_iterations",
    }
}

table! {
    /// The time-averaged indices of the last cycle at the lumen's nodes.
    indices in "extract/": "indices.parquet" {
        NODE = "node",
        X = "x",
        Y = "y",
        Z = "z",
        TAWSS = "tawss",
        OSI = "osi",
        RRT = "rrt",
        ECAP = "ecap",
    }
}

table! {
    /// The named WSS sites: their lumen node and position.
    sites in "extract/": "sites.parquet" {
        SITE = "site",
        NODE = "node",
        X = "x",
        Y = "y",
        Z = "z",
    }
}

table! {
    /// Axial velocity along the sections' lines, a row per point and step.
    profiles in "extract/": "profiles.parquet" {
        SECTION = "section",
        LINE = "line",
        STEP = "step",
        TIME = "time",
        S = "s",
        S_OVER_R = "s_over_r",
        X = "x",
        Y = "y",
        Z = "z",
        AXIAL_VELOCITY = "axial_velocity",
        INSIDE = "inside",
    }
}

table! {
    /// Axial and secondary velocity on the sections' grids, a row per point and step.
    secondary in "extract/": "secondary.parquet" {
        SECTION = "section",
        STEP = "step",
        TIME = "time",
        I = "i",
        J = "j",
        A = "a",
        B = "b",
        X = "x",
        Y = "y",
        Z = "z",
        AXIAL_VELOCITY = "axial_velocity",
        SECONDARY_A = "secondary_a",
        SECONDARY_B = "secondary_b",
        INSIDE = "inside",
    }
}

table! {
    /// The pressure on the bifurcation plane's grid, a row per point and step.
    midplane_pressure in "extract/": "midplane_pressure.parquet" {
        STEP = "step",
        TIME = "time",
        I = "i",
        J = "j",
        A = "a",
        B = "b",
        X = "x",
        Y = "y",
        Z = "z",
        PRESSURE = "pressure",
        INSIDE = "inside",
    }
}

table! {
    /// Flow and mean pressure at the openings, a row per opening and step.
    openings in "extract/": "openings.parquet" {
        STEP = "step",
        TIME = "time",
        OPENING = "opening",
        FLOW = "flow",
        MEAN_PRESSURE = "mean_pressure",
    }
}

table! {
    /// The WSS at the named sites, a row per site and step.
    wss_history in "extract/": "wss_history.parquet" {
        SITE = "site",
        STEP = "step",
        TIME = "time",
        WSS_MAGNITUDE = "wss_magnitude",
        WSS_AXIAL = "wss_axial",
    }
}

table! {
    /// The tube's outer-wall radial displacement along the generator line, and the reference's.
    wall_radial in "extract/": "wall_radial.parquet" {
        STEP = "step",
        TIME = "time",
        Z = "z",
        RADIAL_DISPLACEMENT = "radial_displacement",
        REFERENCE_RADIAL_DISPLACEMENT = "reference_radial_displacement",
    }
}

table! {
    /// The tube wave's arrival at each station and the fitted speeds (row `fit`).
    wave_speed in "extract/": "wave_speed.parquet" {
        STATION = "station",
        Z = "z",
        ARRIVAL_TIME = "arrival_time",
        SPEED = "speed",
        REFERENCE_ARRIVAL_TIME = "reference_arrival_time",
        REFERENCE_SPEED = "reference_speed",
    }
    /// The `station` of the row holding the least-squares fits (the speeds).
    pub const FIT: &str = "fit";
}

table! {
    /// The tube's errors against the analytic flows, a row per quantity.
    validation in "extract/": "validation.parquet" {
        QUANTITY = "quantity",
        MEASURED = "measured",
        ANALYTIC = "analytic",
        RELATIVE_ERROR = "relative_error",
    }
    /// Poiseuille: the mean axial WSS over the middle third of the lumen.
    pub const WSS_MEAN_MIDDLE_THIRD: &str = "wss_mean_middle_third";
    /// Poiseuille: the axial WSS of the middle third's worst node.
    pub const WSS_WORST_NODE_MIDDLE_THIRD: &str = "wss_worst_node_middle_third";
    /// Poiseuille: the drop between the openings' mean pressures.
    pub const PRESSURE_DROP: &str = "pressure_drop";
    /// Womersley: the peak of the mean axial WSS over the last period.
    pub const WSS_HISTORY_PEAK: &str = "wss_history_peak";
    /// Womersley: the worst error of the mean axial WSS over the last period.
    pub const WSS_HISTORY_WORST_ERROR: &str = "wss_history_worst_error";
}

table! {
    /// The mean axial WSS against Womersley's over the last period, a row per step.
    womersley_wss in "extract/": "womersley_wss.parquet" {
        TIME = "time",
        MEASURED = "measured",
        ANALYTIC = "analytic",
    }
}

table! {
    /// A case's mesh and time-step convergence (`convergence table`, in
    /// `out/convergence/<case>/<profile>/`): per study (`mesh` or `time`), simulation and
    /// quantity, its values on three levels, coarse to fine, each refined by `ratio`.
    convergence in "": "convergence.parquet" {
        STUDY = "study",
        SIMULATION = "simulation",
        QUANTITY = "quantity",
        COARSE = "coarse",
        MEDIUM = "medium",
        FINE = "fine",
        RATIO = "ratio",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_the_folder_and_the_file() {
        assert_eq!(log::PATH, "log.parquet");
        assert_eq!(profiles::PATH, "extract/profiles.parquet");
        assert_eq!(profiles::PATH, format!("{EXTRACT_DIR}/{}", profiles::FILE));
        assert_eq!(wave_speed::COLUMNS.len(), 6);
        assert_eq!(wave_speed::COLUMNS[4], "reference_arrival_time");
    }
}
