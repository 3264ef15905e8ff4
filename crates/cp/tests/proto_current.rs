//! The checked-in CP-SAT message types are generated from the checked-in 9.15 schema.
//!
//! `PREFSCHED_UPDATE_PROTO=1 cargo test -p prefsched-cp --test proto_current` rewrites them.

use prost::Message;

#[test]
fn generated_types_match_schema() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let fds_bytes = std::fs::read(format!("{dir}/proto/ortools-9.15.fds.bin")).unwrap();
    let fds = prost_types::FileDescriptorSet::decode(fds_bytes.as_slice()).unwrap();
    let names: Vec<_> = fds.file.iter().map(|f| f.name().to_string()).collect();
    assert_eq!(
        names,
        [
            "ortools/sat/sat_parameters.proto",
            "ortools/sat/cp_model.proto"
        ]
    );
    let out = std::env::temp_dir().join(format!("prefsched-proto-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    prost_build::Config::new()
        .out_dir(&out)
        .compile_fds(fds)
        .unwrap();
    let generated = std::fs::read_to_string(out.join("operations_research.sat.rs")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let checked_in_path = format!("{dir}/src/cpsat/operations_research.sat.rs");
    if std::env::var_os("PREFSCHED_UPDATE_PROTO").is_some() {
        std::fs::write(&checked_in_path, &generated).unwrap();
    }
    let checked_in = std::fs::read_to_string(&checked_in_path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "{checked_in_path} is stale: run PREFSCHED_UPDATE_PROTO=1 cargo test -p prefsched-cp --test proto_current"
    );
}
