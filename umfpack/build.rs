//! Links Debian's UMFPACK, and says what to install when it is missing: without this the
//! linker's "cannot find -lumfpack" is all a newcomer would see.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let found = [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
        "/usr/local/lib",
    ]
    .iter()
    .any(|dir| std::path::Path::new(dir).join("libumfpack.so").exists());
    if !found {
        println!(
            "cargo:warning=libumfpack.so not found: install SuiteSparse and OpenBLAS \
             (`bash tools/setup.sh`, or `apt-get install libsuitesparse-dev libopenblas-dev`)"
        );
    }
    println!("cargo:rustc-link-lib=dylib=umfpack");
}
