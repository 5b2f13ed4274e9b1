//! Options that cannot happen are refused with a message naming the option and its range:
//! management the season cannot apply, thread counts, batch ids; batch output quoted as CSV.

mod common;
use common::{failure, ok};

#[test]
fn fertilizer_after_the_season_or_of_an_unknown_material_or_depth_is_refused() {
    let err = failure(&["season", "--wgen-seed", "3", "--fert", "300:100"]);
    assert!(err.contains("DAP 300"), "{err}");
    assert!(err.contains("after the weather ends (2001-12-31)"), "{err}");
    assert!(err.contains("never be applied"), "{err}");

    for material in ["ZZ999", ""] {
        let err = failure(&[
            "season",
            "--wgen-seed",
            "3",
            "--fert",
            "0:150",
            "--fert-material",
            material,
        ]);
        assert!(err.contains("unknown fertilizer material"), "{err}");
        assert!(err.contains("FE001, FE002"), "the known codes: {err}");
        assert!(err.contains("FE065"), "the known codes: {err}");
    }

    let err = failure(&[
        "season",
        "--wgen-seed",
        "3",
        "--fert",
        "0:150",
        "--fert-depth",
        "-20",
    ]);
    assert!(
        err.contains("fertilizer depth -20 cm is outside 0..=100"),
        "{err}"
    );
    let err = failure(&["season", "--wgen-seed", "3", "--population", "-5"]);
    assert!(err.contains("population -5"), "{err}");

    // what the season reaches is still accepted
    let text = ok(&[
        "season",
        "--wgen-seed",
        "3",
        "--fert",
        "0:150,30:50",
        "--format",
        "csv",
    ]);
    assert!(text.contains("matured"), "{text}");
}

#[test]
fn thread_and_job_counts_follow_one_rule_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("runs.csv");
    std::fs::write(&batch, "id,wgen_seed\na,1\n").unwrap();
    let batch = batch.to_str().unwrap();
    let out = dir.path().join("run");
    let out = out.to_str().unwrap();
    let commands: [Vec<&str>; 4] = [
        vec!["season", "--batch", batch],
        vec![
            "train",
            "--algo",
            "dqn",
            "--wgen",
            "--episodes",
            "1",
            "--out",
            out,
        ],
        vec![
            "crl", "--method", "crl-eq", "--tasks", "t+0,t+1", "--out", out,
        ],
        vec!["bench", "agents"],
    ];
    for n in ["0", "10000"] {
        for cmd in &commands {
            let mut args = cmd.clone();
            args.extend(["--threads", n]);
            let err = failure(&args);
            assert!(
                err.contains(&format!("--threads {n} is outside 1..=")),
                "{args:?}: {err}"
            );
            assert!(err.contains("cores of this machine"), "{args:?}: {err}");
        }
    }
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments/demo.toml");
    let err = failure(&["run", spec, "--jobs", "0", "--out", out]);
    assert!(err.contains("--jobs 0 is outside 1..="), "{err}");
}

#[test]
fn batch_ids_are_quoted_in_the_output_and_must_be_unique() {
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("runs.csv");
    std::fs::write(&batch, "id,wgen_seed\n\"quoted,id\",1\nplain,2\n").unwrap();
    let text = ok(&[
        "season",
        "--batch",
        batch.to_str().unwrap(),
        "--fert",
        "0:150",
    ]);
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert_eq!(&rows[0][0], "quoted,id", "{text}");
    assert_eq!(rows[0].len(), header.len(), "{text}");
    assert!(text.starts_with("id,yield"), "{text}");
    assert!(text.contains("\n\"quoted,id\","), "{text}");

    std::fs::write(&batch, "id,wgen_seed\nsame,1\nother,2\nsame,3\n").unwrap();
    let err = failure(&["season", "--batch", batch.to_str().unwrap()]);
    assert!(
        err.contains("runs.csv:4: id \"same\" is already the id of line 2"),
        "{err}"
    );
}

#[test]
fn a_weather_file_of_several_years_says_which_year_a_season_simulates() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("two.WTH");
    let w = w.to_str().unwrap();
    ok(&[
        "weather", "generate", "--years", "2", "--seed", "4", "--out", w,
    ]);
    let out = common::ok_output(&["season", "--weather", w, "--fert", "0:150"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the weather covers 2001-2002; simulating 2001"),
        "{err}"
    );
}

#[test]
fn generating_past_year_9999_names_the_last_year() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("far.WTH");
    let err = failure(&[
        "weather",
        "generate",
        "--years",
        "3",
        "--first-year",
        "9998",
        "--seed",
        "1",
        "--out",
        w.to_str().unwrap(),
    ]);
    assert!(err.contains("the last year generated, 10000"), "{err}");
}

#[test]
fn force_removes_only_folders_cropcrl_made() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir_all(data.join("sub")).unwrap();
    std::fs::write(data.join("notes.txt"), "keep me").unwrap();
    let d = data.to_str().unwrap();
    let attempts: [&[&str]; 2] = [
        &[
            "train",
            "--algo",
            "dqn",
            "--wgen",
            "--episodes",
            "1",
            "--force",
            "--out",
            d,
        ],
        &[
            "crl", "--method", "crl-eq", "--tasks", "t+0,t+1", "--force", "--out", d,
        ],
    ];
    for args in attempts {
        let err = failure(args);
        assert!(err.contains("cropcrl made"), "{args:?}: {err}");
        assert!(err.contains("holds no"), "{args:?}: {err}");
        assert!(
            data.join("notes.txt").exists() && data.join("sub").is_dir(),
            "{args:?}"
        );
    }
}

#[test]
fn fertilizer_dated_after_maturity_is_reported_as_not_applied() {
    let args = ["season", "--wgen-seed", "3", "--format", "csv", "--fert"];
    let late = common::ok_output(&[&args[..], &["0:150,170:100"]].concat());
    let err = String::from_utf8_lossy(&late.stderr);
    assert!(
        err.contains(
            "note: fertilizer of 100 kg N/ha on 2001-11-13 was not applied: the season ended on"
        ),
        "{err}"
    );
    assert!(err.contains("(matured)"), "{err}");
    let on_time = common::ok_output(&[&args[..], &["0:150"]].concat());
    assert!(
        on_time.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&on_time.stderr)
    );
    // the result is that of the applications the season reached
    assert_eq!(late.stdout, on_time.stdout);

    // in a batch, the note names the row
    let dir = tempfile::tempdir().unwrap();
    let batch = dir.path().join("runs.csv");
    std::fs::write(&batch, "id,wgen_seed,fert\nlate,3,\"0:150,170:100\"\n").unwrap();
    let out = common::ok_output(&["season", "--batch", batch.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("runs.csv:2: row id=late: note: fertilizer of 100 kg N/ha"),
        "{err}"
    );
}
