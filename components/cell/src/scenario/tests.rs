//! Tests of the scenario module: the generator (golden record of the
//! four-slot tasks, larger tasks), the files, and every problem the check finds.

use super::*;
use crate::cell::tests::cell;
use crate::error::{ProblemKind, TaskProblem};

#[test]
fn random_configurations_are_seeded_valid_and_spread() {
    let c = cell();
    let a = Scenario::random(c, DEFAULT_PIECES, 11);
    let b = Scenario::random(c, DEFAULT_PIECES, 11);
    let Ok(a) = a else { panic!("{a:?}") };
    assert_eq!(Some(&a), b.as_ref().ok());
    assert_ne!(
        Some(&a),
        Scenario::random(c, DEFAULT_PIECES, 12).ok().as_ref()
    );
    assert_eq!(a.pieces.len(), 4);
    assert!(a.check(c, &Scenario::generated_name()).is_ok());
    for p in &a.pieces {
        assert!(c.pick_area().contains(p.pick.x, p.pick.y));
        let slot = c.slot(&p.id).map(|s| (s.x, s.y));
        assert_eq!(slot, Some((p.place.x, p.place.y)));
    }
}

#[test]
fn one_arm_pieces_occur() {
    let c = cell();
    let mut single = 0;
    let mut total = 0;
    for seed in 0..40 {
        let Ok(s) = Scenario::random(c, DEFAULT_PIECES, seed) else {
            continue;
        };
        let Ok(r) = s.check(c, &Scenario::generated_name()) else {
            continue;
        };
        single += r
            .handles
            .iter()
            .filter(|h| h.iter().filter(|x| **x).count() == 1)
            .count();
        total += r.handles.len();
    }
    assert!(
        single > 0 && single < total,
        "{single} of {total} pieces reachable by one arm only"
    );
}

#[test]
fn json_round_trip_and_issue_example() {
    let text = r#"{"pieces":[{"id":"red","pick":{"x":0.1,"y":0.05,"yaw":0.3},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}"#;
    let s = Scenario::parse(text, Path::new("s.json"));
    let Ok(s) = s else { panic!("{s:?}") };
    assert_eq!(
        Scenario::parse(&s.to_json(), Path::new("t.json")).ok(),
        Some(s.clone())
    );
    assert!(s.check(cell(), Path::new("s.json")).is_ok());
}

#[test]
fn unreachable_piece_is_named_with_reasons() {
    let text = r#"{"pieces":[{"id":"red","pick":{"x":0.0,"y":0.56,"yaw":0.0},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}"#;
    let s = Scenario::parse(text, Path::new("far.json")).map_err(|e| e.to_string());
    let Ok(s) = s else { panic!("{s:?}") };
    let e = s
        .check(cell(), Path::new("far.json"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("far.json")
            && e.contains("`red`")
            && e.contains("left:")
            && e.contains("out of reach"),
        "{e}"
    );
}

#[test]
fn bad_json_and_overlaps_are_errors() {
    let e = Scenario::parse(
        r#"{"pieces":[{"id":"red","pick":{"x":0.1}}]}"#,
        Path::new("b.json"),
    );
    let e = e.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("b.json") && e.contains("missing field"), "{e}");
    let two = r#"{"pieces":[{"id":"red","pick":{"x":0.0,"y":0.0,"yaw":0.0},"place":{"x":-0.1,"y":0.4,"yaw":0.0}},
                           {"id":"green","pick":{"x":0.01,"y":0.0,"yaw":0.0},"place":{"x":0.1,"y":0.4,"yaw":0.0}}]}"#;
    let s = Scenario::parse(two, Path::new("o.json")).ok();
    let e = s.map(|s| {
        s.check(cell(), Path::new("o.json"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    });
    assert!(
        e.as_deref().is_some_and(|e| e.contains("overlap at pick")
            && e.contains("pieces[0] `red` and pieces[1] `green`")),
        "{e:?}"
    );
}

/// One line of the generator's golden record: count, seed and an FNV-1a
/// hash of every number it drew (exact, `{:?}` of the f64s) or of its error.
fn golden_line(c: &Cell, count: usize, seed: u64) -> String {
    let text = match Scenario::random(c, count, seed) {
        Ok(s) => s
            .pieces
            .iter()
            .map(|p| {
                format!(
                    "{} {:?} {:?} {:?} {:?} {:?} {:?}",
                    p.id, p.pick.x, p.pick.y, p.pick.yaw, p.place.x, p.place.y, p.place.yaw
                )
            })
            .collect::<Vec<_>>()
            .join(";"),
        Err(e) => format!("error {e}"),
    };
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{count} {seed} {hash:016x}")
}

/// The paper's tasks (0..=4 pieces, seeds 0..50) as the generator made them
/// before it knew place areas (`random_golden.txt`, recorded from that
/// generator): the 4-piece experiment's tables rest on them.
#[test]
fn four_slot_tasks_are_those_of_the_recorded_generator() {
    let c = cell();
    let golden = include_str!("random_golden.txt");
    assert_eq!(golden.lines().count(), 250);
    for line in golden.lines() {
        let mut f = line.split(' ');
        let (Some(Ok(count)), Some(Ok(seed))) = (
            f.next().map(str::parse::<usize>),
            f.next().map(str::parse::<u64>),
        ) else {
            panic!("bad golden line {line:?}")
        };
        assert_eq!(
            golden_line(c, count, seed),
            line,
            "Scenario::random(cell, {count}, {seed}) changed: {:?}",
            Scenario::random(c, count, seed)
        );
    }
}

#[test]
fn larger_tasks_are_seeded_valid_and_start_with_the_four_slot_task() {
    let c = cell();
    for n in [1, 3, 8, 12] {
        for seed in [0, 7] {
            let a = Scenario::random(c, n, seed);
            let Ok(a) = a else {
                panic!("{n} pieces, seed {seed}: {a:?}")
            };
            assert_eq!(Scenario::random(c, n, seed).ok().as_ref(), Some(&a));
            assert_eq!(a.pieces.len(), n);
            let r = a.check(c, &Scenario::generated_name());
            assert!(r.is_ok(), "{n} pieces, seed {seed}: {r:?}");
            let four = Scenario::random(c, n.min(4), seed).map(|s| s.pieces).ok();
            assert_eq!(Some(&a.pieces[..n.min(4)]), four.as_deref());
            for (i, p) in a.pieces.iter().enumerate() {
                assert!(c.pick_area().contains(p.pick.x, p.pick.y));
                if i < 4 {
                    assert_eq!(p.id, c.config.slots[i].id);
                } else {
                    assert_eq!(p.id, format!("p{}", i + 1));
                    assert!(
                        c.config
                            .place_areas
                            .iter()
                            .any(|a| a.contains(p.place.x, p.place.y)),
                        "{p:?}"
                    );
                }
            }
        }
        assert_ne!(
            Scenario::random(c, n, 0).ok(),
            Scenario::random(c, n, 1).ok()
        );
    }
}

#[test]
fn more_pieces_than_slots_need_place_areas() {
    let mut c = cell().clone();
    c.config.place_areas.clear();
    let e = Scenario::random(&c, 5, 0)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("5 pieces") && e.contains("[[place_areas]]"),
        "{e}"
    );
    assert!(Scenario::random(&c, 4, 0).is_ok());
}

/// Success rate and time of the generator per size (`cargo test --release
/// -p tma-cell generator_rates -- --ignored --nocapture`).
#[test]
#[ignore = "a measurement: about a minute"]
fn generator_rates() {
    let c = cell();
    for n in [4, 6, 8, 10, 12, 14, 16] {
        let t = std::time::Instant::now();
        let ok = (0..100)
            .filter(|&s| Scenario::random(c, n, s).is_ok())
            .count();
        let ms = t.elapsed().as_secs_f64() * 1e3 / 100.0;
        println!("{n} pieces: {ok}/100 seeds generate, {ms:.1} ms per seed");
        if n <= 12 {
            assert!(ok >= 90, "{n} pieces: only {ok} of 100 seeds");
        }
    }
}

/// Every committed scenario in `models/scenarios/` is valid in the committed cell.
#[test]
fn committed_scenario_files_are_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e == "json"));
    files.sort();
    assert!(files.len() >= 3, "{files:?} in {}", dir.display());
    for f in &files {
        let r = Scenario::load_checked(cell(), f);
        assert!(
            r.is_ok(),
            "{}",
            r.err().map(|e| e.to_string()).unwrap_or_default()
        );
    }
}

/// A valid two-piece task to break: `a` and `b`, both arms reach both.
fn two() -> Scenario {
    let piece = |id: &str, x: f64, y: f64| ScenarioPiece {
        id: id.into(),
        pick: PlanarPose {
            x,
            y: 0.0,
            yaw: 0.0,
        },
        place: PlanarPose { x, y, yaw: 0.0 },
    };
    Scenario {
        pieces: vec![piece("a", -0.05, 0.3), piece("b", 0.05, -0.3)],
    }
}

fn problems(s: &Scenario) -> Vec<TaskProblem> {
    match s.check(cell(), Path::new("t.json")) {
        Err(CellError::InvalidTask { problems, .. }) => problems,
        other => panic!("expected InvalidTask, got {other:?}"),
    }
}

#[test]
fn every_kind_of_problem_is_found_and_named() {
    assert!(two().check(cell(), Path::new("t.json")).is_ok());
    type Edit = fn(&mut Scenario);
    let cases: [(Edit, ProblemKind, &str, &[&str]); 10] = [
        (|s| s.pieces.clear(), ProblemKind::NoPieces, "pieces", &[]),
        (
            |s| s.pieces[1].id = " ".into(),
            ProblemKind::EmptyId,
            "pieces[1].id",
            &[" "],
        ),
        (
            |s| s.pieces[1].id = "a".into(),
            ProblemKind::DuplicateId,
            "pieces[1].id",
            &["a", "a"],
        ),
        (
            |s| s.pieces[0].place.yaw = f64::NAN,
            ProblemKind::NotFinite,
            "pieces[0].place.yaw",
            &["a"],
        ),
        (
            |s| s.pieces[1].pick.y = -11.0,
            ProblemKind::OutOfRange,
            "pieces[1].pick.y",
            &["b"],
        ),
        (
            |s| s.pieces[1].place.y = -0.59,
            ProblemKind::OffTable,
            "pieces[1].place",
            &["b"],
        ),
        (
            |s| s.pieces[1].pick.x = -0.02,
            ProblemKind::OverlapAtPick,
            "pieces[1].pick",
            &["a", "b"],
        ),
        (
            |s| {
                s.pieces[1].place = PlanarPose {
                    x: -0.05,
                    y: 0.3,
                    yaw: 1.0,
                }
            },
            ProblemKind::SamePlace,
            "pieces[1].place",
            &["a", "b"],
        ),
        (
            |s| {
                s.pieces[1].place = PlanarPose {
                    x: -0.03,
                    y: 0.33,
                    yaw: 0.0,
                }
            },
            ProblemKind::OverlapAtPlace,
            "pieces[1].place",
            &["a", "b"],
        ),
        (
            |s| {
                s.pieces[1].place = PlanarPose {
                    x: -0.04,
                    y: 0.01,
                    yaw: 0.0,
                }
            },
            ProblemKind::PlaceOnPick,
            "pieces[1].place",
            &["b", "a"],
        ),
    ];
    for (edit, kind, field, pieces) in cases {
        let mut s = two();
        edit(&mut s);
        let ps = problems(&s);
        let p = ps.iter().find(|p| p.kind == kind);
        let Some(p) = p else {
            panic!("{kind:?} not found in {ps:?}")
        };
        assert_eq!(p.field, field, "{p:?}");
        assert_eq!(
            p.pieces,
            pieces.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            "{p:?}"
        );
        for id in pieces {
            assert!(p.message.contains(&format!("`{id}`")), "{p}");
        }
    }
    let mut s = two();
    s.pieces[1].place = PlanarPose {
        x: -0.04,
        y: 0.01,
        yaw: 0.0,
    };
    let e = problems(&s)
        .into_iter()
        .map(|p| p.message)
        .collect::<String>();
    assert!(e.contains("orders no piece before another"), "{e}");
    let mut s = two();
    s.pieces[0].pick = PlanarPose {
        x: 0.0,
        y: 0.56,
        yaw: 0.0,
    };
    let ps = problems(&s);
    assert_eq!(ps.len(), 1, "{ps:?}");
    assert_eq!(
        (ps[0].kind, ps[0].field.as_str()),
        (ProblemKind::Unreachable, "pieces[0]")
    );
    assert!(
        ps[0].message.contains("left:") && ps[0].message.contains("right:"),
        "{}",
        ps[0]
    );
}

/// The issue's case: a task with several bad pieces names every one, in one error.
#[test]
fn three_bad_pieces_are_all_named_in_one_error() {
    let mut s = two();
    let extra = |id: &str, x: f64| ScenarioPiece {
        id: id.into(),
        pick: PlanarPose {
            x,
            y: 0.15,
            yaw: 0.0,
        },
        place: PlanarPose {
            x,
            y: -0.4,
            yaw: 0.0,
        },
    };
    s.pieces.push(extra("c", 0.0));
    s.pieces.push(extra("d", 0.15));
    assert!(s.check(cell(), Path::new("t.json")).is_ok());
    s.pieces[0].pick.x = f64::INFINITY; // a: not finite
    s.pieces[2].place.x = 0.0; // c: fine alone …
    s.pieces[3].place = s.pieces[2].place; // … but d has c's place
    s.pieces[1].place.x = 0.89; // b: off the table
    let e = s
        .check(cell(), Path::new("three.json"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    for needle in [
        "three.json",
        "pieces[0] `a`",
        "pieces[1] `b`",
        "pieces[2] `c` and pieces[3] `d`",
        "3 problems",
        "nothing was planned or moved",
    ] {
        assert!(e.contains(needle), "{needle:?} missing in\n{e}");
    }
    assert_eq!(e.lines().count(), 4, "{e}");
}
