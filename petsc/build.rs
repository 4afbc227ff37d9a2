//! Compiles the C shim against Debian's PETSc (pkg-config `PETSc`) with the MPI compiler
//! wrapper, and links both; says what to install when either is missing.

use std::process::Command;

fn output(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/shim.c");
    let missing = "install MPI and PETSc (`bash tools/setup.sh --mpi`, or `apt-get install \
                   libpetsc-real-dev libopenmpi-dev openmpi-bin`)";
    let (Some(cflags), Some(libs)) = (
        output("pkg-config", &["--cflags", "PETSc"]),
        output("pkg-config", &["--libs", "PETSc"]),
    ) else {
        panic!("pkg-config finds no PETSc: {missing}");
    };
    let Some(mpi_link) =
        output("mpicc", &["--showme:link"]).or_else(|| output("mpicc", &["-link_info"]))
    else {
        panic!("no mpicc: {missing}");
    };
    let mut build = cc::Build::new();
    build.compiler("mpicc").file("src/shim.c").warnings(true);
    for flag in cflags.split_whitespace().filter(|f| f.starts_with("-I")) {
        build.include(&flag[2..]);
    }
    build.compile("petsc_shim");
    for flag in libs.split_whitespace().chain(mpi_link.split_whitespace()) {
        if let Some(dir) = flag.strip_prefix("-L") {
            println!("cargo:rustc-link-search=native={dir}");
            println!("cargo:rustc-link-arg=-Wl,-rpath,{dir}");
        } else if let Some(lib) = flag.strip_prefix("-l") {
            println!("cargo:rustc-link-lib=dylib={lib}");
        }
    }
}
