//! Links Debian's CHOLMOD, and says what to install when it is missing: without this the
//! linker's "cannot find -lcholmod" is all a newcomer would see.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let candidates = [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
        "/usr/local/lib",
    ]
    .map(|dir| std::path::Path::new(dir).join("libcholmod.so"));
    // Watch the library where it is, or, while it is missing, every place it may appear
    // (a missing path reruns this script on each build): otherwise cargo would replay the
    // warning below from its cache after the set-up had installed it.
    let found = candidates.iter().find(|path| path.exists());
    for path in found.map_or(&candidates[..], std::slice::from_ref) {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    if found.is_none() {
        println!(
            "cargo:warning=libcholmod.so not found: install SuiteSparse and OpenBLAS \
             (`bash tools/setup.sh`, or `apt-get install libsuitesparse-dev libopenblas-dev`)"
        );
    }
    println!("cargo:rustc-link-lib=dylib=cholmod");
}
