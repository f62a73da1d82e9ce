//! Configs: the shipped ones parse to the reference set-up; bad input gets an error naming the
//! file, key and value.

mod common;

use interactive_inference::config::{load, parse};
use interactive_inference::maze::Role;
use std::path::Path;

#[test]
fn shipped_configs_parse_to_the_experiments_of_model_md_11() {
    for (file, white, goal, runs, trials) in [
        ("sim1_leaderless.yaml", Role::Follower, None, 100, 30),
        ("sim1_no_interactive_inference.yaml", Role::Follower, None, 100, 30),
        ("sim2_leader_red.yaml", Role::Leader, Some("red"), 100, 30),
        ("sim2_leader_blue.yaml", Role::Leader, Some("blue"), 100, 30),
        ("sim2_no_epistemic.yaml", Role::Leader, Some("red"), 100, 30),
        ("sim1_changes_of_mind.yaml", Role::Follower, None, 1, 100),
    ] {
        let cfg = load(&common::config(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let e = &cfg.experiment;
        assert_eq!(e.agents[0].role, white, "{file}");
        assert_eq!(e.agents[1].role, Role::Follower, "{file}");
        assert_eq!(e.joint_goal.map(|g| g.name()), goal, "{file}");
        assert_eq!((cfg.experiment.runs, e.trials), (runs, trials), "{file}");
        assert_eq!((e.agents[0].precision.alpha, e.agents[1].precision.alpha), (64.0, 128.0));
        assert_eq!((e.agents[0].start.number(), e.agents[1].start.number()), (19, 3));
        assert_eq!(cfg.node, "/**");
    }
    let com = load(&common::config("sim1_changes_of_mind.yaml")).unwrap();
    let trials: Vec<usize> = com.experiment.changes_of_mind.iter().map(|c| c.trial).collect();
    assert_eq!(trials, vec![21, 41, 61, 81]);
}

fn sim1_text() -> String {
    std::fs::read_to_string(common::config("sim1_leaderless.yaml")).unwrap()
}

fn err(text: &str) -> String {
    parse(Path::new("my_experiment.yaml"), text).unwrap_err().to_string()
}

#[test]
fn unknown_keys_are_rejected_with_file_and_key() {
    let e = err(&sim1_text().replace("    seed: 100", "    seed: 100\n    sede: 3"));
    assert!(e.contains("my_experiment.yaml") && e.contains("sede"), "{e}");
    let e = err(&sim1_text().replace("      alpha: 64.0", "      alpha: 64.0\n      gamma: 1.0"));
    assert!(e.contains("gamma"), "{e}");
    let e = err(&sim1_text().replace("      efe: full", "      efe: fulll"));
    assert!(e.contains("fulll") && e.contains("risk_only"), "{e}");
}

#[test]
fn bad_values_name_file_key_and_value() {
    let e = err(&sim1_text().replace("      alpha: 64.0", "      alpha: -3.0"));
    assert!(e.contains("my_experiment.yaml") && e.contains("white.alpha") && e.contains("-3"), "{e}");
    let e = err(&sim1_text().replace("      start: 3", "      start: 22"));
    assert!(e.contains("grey.start") && e.contains("22") && e.contains("1..21"), "{e}");
    let e = err(&sim1_text().replace("    runs: 100", "    runs: many"));
    assert!(e.contains("my_experiment.yaml") && e.contains("runs"), "{e}");
    let e = err(&sim1_text().replace("      role: follower\n      start: 19", "      role: leader\n      start: 19"));
    assert!(e.contains("white.role") && e.contains("joint_goal"), "{e}");
    let e = err(&sim1_text().replace("\".#.#.\", \".....\", \".#.#.\"", "\".#.#.\", \"..x..\", \".#.#.\""));
    assert!(e.contains("maze.rows") && e.contains("'x'"), "{e}");
    let e = err("/**:\n  ros__parameters:\n    experiment: x\n");
    assert!(e.contains("white"), "{e}");
    let e = err(&format!("{}\n{}", sim1_text(), sim1_text().replace("/**:", "other_node:")));
    assert!(e.contains("exactly one node section"), "{e}");
}

#[test]
fn other_grids_and_plans_are_accepted() {
    let text = sim1_text()
        .replace("rows: [\".....\", \".#.#.\", \".....\", \".#.#.\", \".....\"]", "rows: [\"...\", \"...\", \"...\"]")
        .replace("red_goal: 10", "red_goal: 4")
        .replace("blue_goal: 12", "blue_goal: 6")
        .replace("corridor: [7, 11, 15]", "corridor: [5]")
        .replace("start: 19", "start: 8")
        .replace("start: 3", "start: 2")
        .replace("horizon: 9", "horizon: 4")
        .replace("plans: [\"paper\"]", "plans: [\"LWWW/RWWW\", \"RWWW/LWWW\", \"LUWW/RUWW\", \"WWWW/WWWW\"]");
    let cfg = parse(Path::new("small.yaml"), &text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cfg.experiment.maze.grid.n_cells(), 9);
    assert_eq!(cfg.experiment.plans.len(), 4);
    let mut exp = cfg.experiment;
    exp.trials = 4;
    let records =
        interactive_inference::protocol::run_trials(&exp, 1, |s| interactive_inference::dyad::SeededDraws::new(1, s))
            .unwrap();
    assert_eq!(records.len(), 4);
}

#[test]
fn values_that_parse_but_mean_nothing_are_errors_naming_the_key() {
    let text = sim1_text();
    for (from, to, key, says) in [
        ("      alpha: 64.0", "      alpha: 1.0e308", "white.alpha", "[1e-3, 1e6]"),
        ("      alpha: 64.0", "      alpha: 5.0e-324", "white.alpha", "[1e-3, 1e6]"),
        (
            "      beta: 4.0\n      lambda: 0.25\n      precision_iterations: 8\n    grey:",
            "      beta: 0.0\n      lambda: 0.25\n      precision_iterations: 8\n    grey:",
            "white.beta",
            "positive",
        ),
        ("      eta: 0.5", "      eta: 1.5", "between_trials.eta", "[0, 1]"),
        ("      eta: 0.5", "      eta: 1.0e308", "between_trials.eta", "[0, 1]"),
        ("plans: [\"paper\"]", "plans: [\"/\"]", "maze.plans", "one per step"),
        ("plans: [\"paper\"]", "plans: [\"UULLDWWWW/UU\"]", "maze.plans", "has 2 moves"),
        ("corridor: [7, 11, 15]", "corridor: []", "maze.corridor", "at least one cell"),
        ("corridor: [7, 11, 15]", "corridor: [7, 11, 7]", "maze.corridor", "listed twice"),
        ("    runs: 100\n    trials: 30", "    runs: 100000\n    trials: 200", "trials", "runs × trials = 20000000"),
        ("    trials: 30", "    trials: 1000000000", "trials", "at most 100000"),
        ("    experiment: sim1_leaderless", "    experiment: null", "experiment", "expected a string"),
        ("    experiment: sim1_leaderless", "    experiment: \"  \"", "experiment", "must not be empty"),
    ] {
        assert!(text.contains(from), "{from}");
        let e = err(&text.replacen(from, to, 1));
        assert!(e.contains("my_experiment.yaml") && e.contains(key) && e.contains(says), "{to}: {e}");
    }
    let grid = |n: usize| format!("[{}]", vec![format!("\"{}\"", ".".repeat(n)); n].join(", "));
    let e = err(&text.replace(r#"[".....", ".#.#.", ".....", ".#.#.", "....."]"#, &grid(40)));
    assert!(e.contains("maze.rows") && e.contains("at most 32"), "{e}");
    let e = err(&text.replace(r#"[".....", ".#.#.", ".....", ".#.#.", "....."]"#, &grid(20)));
    assert!(e.contains("maze.rows") && e.contains("400 open cells; at most 256"), "{e}");
}

#[test]
fn a_missing_key_takes_its_listed_default_and_the_manifest_says_so() {
    // Deleting one between-trials key takes its default, like deleting the whole section.
    let text = sim1_text().replace("      eta: 0.5\n", "");
    let cfg = parse(Path::new("my_experiment.yaml"), &text).unwrap();
    assert_eq!(cfg.experiment.between_trials.eta, 0.5);
    let json: serde_json::Value = serde_json::to_value(&cfg.raw).unwrap();
    assert_eq!(json["between_trials"]["eta"], 0.5, "the parsed config, as manifests write it, states the default");
    assert_eq!(json["variant"]["efe"], "full");
}

#[test]
fn changes_of_mind_may_not_list_a_trial_twice() {
    let text = std::fs::read_to_string(common::config("sim1_changes_of_mind.yaml")).unwrap();
    let twice = text.replace("trials: [21, 41, 61, 81]", "trials: [21, 41, 41, 81]");
    assert_ne!(twice, text);
    let e = err(&twice);
    assert!(e.contains("changes_of_mind.trials") && e.contains("trial 41 is listed twice"), "{e}");
}

/// `study` checks the study file, the participant id and every condition before it creates a
/// folder or starts a node: each error names what is wrong, and nothing is written.
#[test]
fn a_bad_study_is_refused_before_anything_starts() {
    let dir = std::env::temp_dir().join(format!("ii-study-errors-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::config("studies/example.yaml")).unwrap();
    let experiment = common::config("sim2_leader_red.yaml").display().to_string();
    let text = text.replace("../sim2_leader_red.yaml", &experiment);
    let study = |name: &str, text: &str, id: &str| {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
            .args(["study", "--config"])
            .arg(&file)
            .args(["--participant", id, "--out"])
            .arg(dir.join("out"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let bad_goal = text.replace("joint_goal: blue", "joint_goal: green");
    let e = study("goal.yaml", &bad_goal, "P1");
    assert!(e.contains("condition `agent_leads_blue`") && e.contains("joint_goal") && e.contains("green"), "{e}");
    let e = study("ok.yaml", &text, "P1/../x");
    assert!(e.contains("--participant") && e.contains("P1/../x"), "{e}");
    let e = study("person.yaml", &text.replace("person: white", "person: red"), "P1");
    assert!(e.contains("person.yaml") && e.contains("`person` = red"), "{e}");
    assert!(!dir.join("out").exists(), "nothing may be written for a refused study");
}
