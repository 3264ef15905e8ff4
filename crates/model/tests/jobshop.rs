//! Job-shop files in (OR-Library / JSPLIB and Taillard formats): every file of data/jobshop
//! imports into a valid instance whose shape gives the same shop back, the OR-Library text
//! written from it reads the same, Taillard's ta01 equals its OR-Library form, and bad files
//! are refused with the line that is wrong.

use prefsched_model::{
    lower_bound, parse_jobshop, parse_problem, JobShop, JobShopFormat, LoadError,
};
use prefsched_testkit::{data, read_json};

fn files() -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(data("jobshop"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_file_round_trips() {
    let optima = read_json("jobshop/optima.json");
    let files = files();
    assert!(files.len() >= 10);
    for f in files {
        let name = f.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&f).unwrap();
        let shop = parse_jobshop(&text, &name, JobShopFormat::Auto).unwrap();
        let meta = &optima[&name];
        assert_eq!(
            shop.jobs.len() as u64,
            meta["jobs"].as_u64().unwrap(),
            "{name}"
        );
        assert_eq!(
            shop.machines as u64,
            meta["machines"].as_u64().unwrap(),
            "{name}"
        );
        assert!(shop.jobs.iter().all(|j| j.len() == shop.machines), "{name}");
        let json = shop.to_instance_json(&name).to_string();
        let p = parse_problem(&json, &name).unwrap();
        assert_eq!(p.tasks.len(), shop.jobs.len() * shop.machines);
        assert_eq!(p.agents.len(), shop.machines);
        // Each job is a chain: one precedence per consecutive pair of its operations.
        assert_eq!(p.precedences.len(), shop.jobs.len() * (shop.machines - 1));
        // The shop the instance holds is the file's, and its OR-Library text reads the same.
        let back = JobShop::of(&p).expect("an imported instance has the job-shop shape");
        assert_eq!(back, shop, "{name}");
        let again = parse_jobshop(&back.to_orlib(), &name, JobShopFormat::OrLibrary).unwrap();
        assert_eq!(again, shop, "{name}");
        // No schedule is shorter than the lower bound; the known optimum is not below it.
        let opt = meta["optimum"].as_i64().unwrap();
        assert!(lower_bound(&p).value() <= opt, "{name}");
    }
}

#[test]
fn taillard_format_reads_as_its_orlib_form() {
    let text = std::fs::read_to_string(data("jobshop/ta01.txt")).unwrap();
    let ta = parse_jobshop(&text, "ta01", JobShopFormat::Taillard).unwrap();
    assert_eq!(
        ta,
        parse_jobshop(&text, "ta01", JobShopFormat::Auto).unwrap()
    );
    assert_eq!((ta.jobs.len(), ta.machines), (15, 15));
    // Taillard's first job: times 94 66 10 …, machines 7 13 5 … (from 1).
    assert_eq!(&ta.jobs[0][..3], &[(6, 94), (12, 66), (4, 10)]);
    let orlib = ta.to_orlib();
    assert_eq!(
        parse_jobshop(&orlib, "ta01", JobShopFormat::OrLibrary).unwrap(),
        ta
    );
}

#[test]
fn zero_durations_are_milestones_and_kept() {
    let shop = parse_jobshop("2 2\n0 0 1 5\n1 3 0 0\n", "z", JobShopFormat::OrLibrary).unwrap();
    assert_eq!(shop.jobs, vec![vec![(0, 0), (1, 5)], vec![(1, 3), (0, 0)]]);
    let p = parse_problem(&shop.to_instance_json("z").to_string(), "z").unwrap();
    assert_eq!(p.tasks[0].duration, 0);
}

fn refused(text: &str, format: JobShopFormat, line: usize, words: &[&str]) {
    let e = parse_jobshop(text, "bad.txt", format).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, LoadError::JobShop { line: l, .. } if l == line),
        "line {line}: {msg}"
    );
    assert!(msg.starts_with(&format!("bad.txt:{line}: ")), "{msg}");
    for w in words {
        assert!(msg.contains(w), "{w:?} in {msg}");
    }
}

#[test]
fn bad_files_are_refused_with_their_line() {
    use JobShopFormat::{Auto, OrLibrary, Taillard};
    refused("", Auto, 1, &["jobs machines"]);
    refused("# only a comment\n", OrLibrary, 1, &["jobs machines"]);
    // A job line with too few or too many numbers is named, whichever job it is.
    refused(
        "2 2\n0 3 1 4\n1 2 0\n",
        OrLibrary,
        3,
        &["this job line has 3 numbers, expected 4"],
    );
    refused(
        "2 2\n0 3 1\n1 2 0 4\n",
        OrLibrary,
        2,
        &["this job line has 3 numbers, expected 4"],
    );
    refused(
        "2 2\n0 3 1 4\n1 2 0 5 9\n",
        OrLibrary,
        3,
        &["this job line has 5 numbers"],
    );
    refused(
        "2 2\n0 3 1 4\n1 2 0 5\n9\n",
        OrLibrary,
        4,
        &["more numbers"],
    );
    refused(
        "2 2\n0 3 2 4\n1 2 0 5\n",
        OrLibrary,
        2,
        &["machine 2", "0..=1"],
    );
    refused(
        "2 2\n0 3 1 -4\n1 2 0 5\n",
        OrLibrary,
        2,
        &["duration", "-4"],
    );
    refused(
        "2 2\n0 3 1 x\n1 2 0 5\n",
        OrLibrary,
        2,
        &["\"x\"", "whole number"],
    );
    refused("0 2\n", OrLibrary, 1, &["number of jobs"]);
    let ta = "Nb of jobs, Nb of Machines\n 2 2\nTimes\n 3 4\n 2 5\nMachines\n 1 2\n 2 1\n";
    assert!(parse_jobshop(ta, "ok", Taillard).is_ok());
    refused(
        &ta.replace("Machines\n 1 2", "Machines\n 1 3"),
        Taillard,
        7,
        &["machine 3", "1..=2"],
    );
    refused(
        &ta.replace(" 2 5\n", " 2\n"),
        Taillard,
        5,
        &["expected 4 durations", "found 3"],
    );
    refused(
        &ta.replace("Machines\n 1 2\n 2 1\n", ""),
        Taillard,
        5,
        &["\"Machines\""],
    );
}
