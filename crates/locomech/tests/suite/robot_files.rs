//! Robot files: keys and lines in errors, dispatch on the number of joints, metrics, and
//! the example files against the built-in robots.

use locomech::model::{AnyChain, CHAIN_JOINTS, MetricChoice, Robot, parse};
use locomech::system::viscous_chain::{Drag, ViscousChain};
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use locomech::with_chain;
use nalgebra::SMatrix;

const SNAKE: &str = "kind = \"kinematic-chain\"\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n";

#[test]
fn errors_name_the_key_and_line() {
    let cases: Vec<(String, &str)> = vec![
        ("kind = \"snake\"\n".into(), "kind"),
        ("[[links]]\nlength = 1\n".into(), "kind"),
        (
            SNAKE.replace(
                "length = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]",
                "lenght = 1.0\nwheel = {}\n[[links]]\nlength = 1.0\nwheel = {}\n[[links]]",
            ),
            "links[0].lenght",
        ),
        (SNAKE.replacen("length = 1.0", "length = -1.0", 2), "links[0].length"),
        (SNAKE.replacen("length = 1.0", "length = nan", 1), "links[0].length"),
        (
            SNAKE.replacen("wheel = {}", "wheel = { position = 0.7 }", 1),
            "links[0].wheel.position",
        ),
        (format!("{SNAKE}[frame]\nlink = 4\n"), "frame.link"),
        (format!("{SNAKE}[frame]\nkind = \"centre-of-mass\"\n"), "links[0].mass"),
        (SNAKE.replacen("wheel = {}\n", "", 1), "links"),
        ("kind = \"kinematic-chain\"\nlinks = [\n".into(), ""),
    ];
    for (text, key) in cases {
        let e = match parse(&text) {
            Ok(Robot::Chain(c)) => c.chain::<2>().unwrap_err(),
            Ok(other) => panic!("{other:?}"),
            Err(e) => e,
        };
        assert_eq!(e.key, key, "{text}: {e}");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
}

#[test]
fn chains_dispatch_on_their_number_of_joints() {
    let wheeled = "[[links]]\nlength = 1.0\nwheel = {}\n";
    let bare = "[[links]]\nlength = 0.5\n";
    for links in 1..=8 {
        // three wheels (the first link and the last two) fix the body velocity; fewer
        // links have a wheel each
        let body: String = (0..links)
            .map(|k| if k == 0 || k + 2 >= links { wheeled } else { bare })
            .collect();
        let text = format!("kind = \"kinematic-chain\"\n{body}");
        let Ok(Robot::Chain(spec)) = parse(&text) else {
            panic!("{text}")
        };
        match spec.any_chain() {
            Ok(chain) => {
                assert!(CHAIN_JOINTS.contains(&(links - 1)), "{links} links");
                assert_eq!(chain.joints(), links - 1);
                assert_eq!(with_chain!(&chain, c => c.lengths().len()), links);
            }
            Err(e) if (3..=6).contains(&links) => panic!("{links} links: {e}"),
            // too few links fail on the chain itself; too many on the dispatch
            Err(e) => assert_eq!(e.key, "links", "{links} links: {e}"),
        }
    }
}

#[test]
fn a_metric_is_read_and_checked() {
    let with = |m: &str| format!("{SNAKE}[metric]\nmatrix = {m}\n");
    let Ok(Robot::Chain(c)) = parse(&with("[[2.0, 0.5], [0.5, 1.0]]")) else {
        panic!()
    };
    assert_eq!(
        c.metric::<2>().unwrap(),
        Some(SMatrix::<f64, 2, 2>::new(2.0, 0.5, 0.5, 1.0))
    );
    let Ok(Robot::Chain(plain)) = parse(SNAKE) else {
        panic!()
    };
    assert_eq!(plain.metric::<2>().unwrap(), None);
    for (m, key, words) in [
        ("[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]", "metric.matrix", "must be 2×2"),
        ("[[1.0], [0.0, 1.0]]", "metric.matrix", "must be 2×2"),
        ("[[1.0, 0.2], [0.1, 1.0]]", "metric.matrix", "symmetric"),
        ("[[1.0, 2.0], [2.0, 1.0]]", "metric.matrix", "positive definite"),
        ("[[1.0, 0.0], [0.0, 0.0]]", "metric.matrix", "positive definite"),
        ("[[1.0, 0.0], [0.0, nan]]", "metric.matrix[1][1]", "finite"),
    ] {
        let Ok(Robot::Chain(c)) = parse(&with(m)) else {
            panic!("{m}")
        };
        // the chain itself is refused too: a file is checked as a whole
        let e = c.chain::<2>().unwrap_err();
        assert_eq!(e.key, key, "{m}: {e}");
        assert!(e.to_string().contains(words), "{m}: {e}");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
    let e = parse(&format!("{SNAKE}[metric]\nmatrx = [[1.0]]\n")).unwrap_err();
    assert!(e.key.starts_with("metric"), "{e}");
}

#[test]
fn the_paper_snake_file_is_the_built_in_snake() {
    let Ok(Robot::Chain(c)) = parse(SNAKE) else { panic!() };
    assert_eq!(
        c.chain::<2>().unwrap(),
        WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
    );
}

const PURCELL: &str = include_str!("../../../../examples/robots/purcell-swimmer.toml");

#[test]
fn the_purcell_file_is_the_library_swimmer() {
    let Ok(Robot::Viscous(spec)) = parse(PURCELL) else {
        panic!()
    };
    assert_eq!(spec.joints(), 2);
    assert_eq!(
        spec.chain::<2>().unwrap(),
        ViscousChain::purcell(2.0, BodyFrame::Middle)
            .unwrap()
            .with_frame(BodyFrame::Link { index: 1, offset: 0.0 })
            .unwrap()
    );
    assert_eq!(spec.metric::<2>().unwrap(), Some(MetricChoice::Power));
    let AnyChain::J2(chain) = spec.any_chain().unwrap() else {
        panic!()
    };
    assert_eq!(chain.kind(), "viscous-chain");
    assert!(chain.power_metric().is_some());
    // per-link drag overrides the top level key by key
    let text = PURCELL.replacen(
        "[[links]]\nlength = 1.0\n",
        "[[links]]\nlength = 1.0\ndrag = { normal = 3.0 }\n",
        1,
    );
    let Ok(Robot::Viscous(spec)) = parse(&text) else {
        panic!()
    };
    let sw = spec.chain::<2>().unwrap();
    assert_eq!(sw.links()[0].drag, Drag::new(1.0, 3.0).unwrap());
    assert_eq!(sw.links()[1].drag, Drag::new(1.0, 2.0).unwrap());
}

#[test]
fn swimmer_errors_name_the_key() {
    let cases: Vec<(String, &str, &str)> = vec![
        (PURCELL.replace("ratio = 2.0", "ratio = 0.0"), "drag.ratio", "positive"),
        (PURCELL.replace("ratio = 2.0", "ratio = -2.0"), "drag.ratio", "positive"),
        (PURCELL.replace("ratio = 2.0", "ratio = nan"), "drag.ratio", "finite"),
        (
            PURCELL.replace("tangential = 1.0", "tangential = -1.0"),
            "drag.tangential",
            "non-negative",
        ),
        (
            PURCELL.replace("tangential = 1.0", "tangential = 0.0"),
            "drag.ratio",
            "tangential",
        ),
        (
            PURCELL.replace("ratio = 2.0", "ratio = 2.0\nnormal = 2.0"),
            "drag",
            "not both",
        ),
        (
            PURCELL.replace("ratio = 2.0", "ration = 2.0"),
            "drag.ration",
            "unknown field",
        ),
        (PURCELL.replace("ratio = 2.0\n", ""), "links[0].drag", "missing"),
        (
            PURCELL.replacen("length = 1.0", "length = nan", 2),
            "links[0].length",
            "finite",
        ),
        (
            PURCELL.replacen("length = 1.0", "lenght = 1.0", 1),
            "links[0]",
            "lenght",
        ),
        (
            PURCELL.replacen(
                "[[links]]\nlength = 1.0\n",
                "[[links]]\nlength = 1.0\ndrag = { ratio = -1 }\n",
                1,
            ),
            "links[0].drag.ratio",
            "positive",
        ),
        (PURCELL.replace("link = 2", "link = 5"), "frame.link", "not a link"),
        (
            PURCELL.replace("kind = \"power\"", "kind = \"joules\""),
            "metric.kind",
            "unknown",
        ),
        (
            PURCELL.replace(
                "kind = \"power\"",
                "kind = \"power\"\nmatrix = [[1.0, 0.0], [0.0, 1.0]]",
            ),
            "metric.matrix",
            "not both",
        ),
        (
            PURCELL.replace("kind = \"power\"", "matrix = [[1.0, 0.0], [0.0, -1.0]]"),
            "metric.matrix",
            "positive definite",
        ),
    ];
    for (text, key, words) in cases {
        let e = match parse(&text) {
            Ok(Robot::Viscous(spec)) => spec.any_chain().unwrap_err(),
            Ok(other) => panic!("{other:?}"),
            Err(e) => e,
        };
        assert!(e.key.starts_with(key), "{text}: {e}");
        assert!(e.to_string().contains(words), "{text}: {e}");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
    // two links: a line of shapes, no swimming
    let two = PURCELL
        .replacen("[[links]]\nlength = 1.0\n", "", 1)
        .replace("link = 2", "link = 1");
    let Ok(Robot::Viscous(spec)) = parse(&two) else {
        panic!()
    };
    assert!(spec.any_chain().unwrap_err().to_string().contains("scallop"));
    assert!(spec.chain::<1>().is_ok());
    // the power metric belongs to swimmers
    let snake = format!("{SNAKE}[metric]\nkind = \"power\"\n");
    let Ok(Robot::Chain(c)) = parse(&snake) else { panic!() };
    assert_eq!(c.chain::<2>().unwrap_err().key, "metric.kind");
}
