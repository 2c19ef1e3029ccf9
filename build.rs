//! Builds the C++ shim around CGAL's Regular_triangulation_3 (Debian's libcgal-dev).

fn main() {
    println!("cargo:rerun-if-changed=cpp/regular_shim.cpp");
    let cgal = std::path::Path::new("/usr/include/CGAL/Regular_triangulation_3.h");
    if !cgal.exists() {
        panic!(
            "CGAL headers not found ({}). Install them: apt-get install -y libcgal-dev libgmp-dev libmpfr-dev",
            cgal.display()
        );
    }
    cc::Build::new()
        .cpp(true)
        .file("cpp/regular_shim.cpp")
        .flag("-std=c++17")
        .flag("-frounding-math")
        .flag_if_supported("-Wno-unused-parameter")
        .opt_level(3)
        .define("NDEBUG", None)
        .define("CGAL_NDEBUG", None)
        .compile("twophase_cgal");
    println!("cargo:rustc-link-lib=gmp");
    println!("cargo:rustc-link-lib=mpfr");
}
