//! General wheeled chains (four to six links, off-centre and angled wheels, frames on a link at
//! an offset and at the centre of mass) against the SymPy/mpmath oracle
//! `../oracle/chain_oracle.py`, which derives the connection from the world positions of the
//! wheels' contact points. Every chain is built from its description in
//! `chain_reference.json`; errors are normwise relative (the largest deviation over the largest
//! reference entry of the quantity).

use crate::oracle_json::{array, case, flat, nums, rel_err};
use locomech::connection::{LocalConnection, Slice, joint_pairs};
use locomech::gait::{FourierGait, reconstruct};
use locomech::model::{Robot, parse};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, Link, Wheel, WheeledChain};
use serde_json::Value;

/// Connection values: `A`, `dA_ij`, `[A_i, A_j]` and slices of `dA`.
const CONNECTION_TOL: f64 = 1e-12;
/// Net displacements of a gait cycle reconstructed at `rtol = 1e-12`.
const GAIT_TOL: f64 = 1e-10;

fn reference() -> Value {
    serde_json::from_str(include_str!("../oracle/chain_reference.json")).unwrap()
}

fn frame_of(v: &Value) -> BodyFrame {
    match v["kind"].as_str().unwrap() {
        "link1" => BodyFrame::Link1,
        "link" => BodyFrame::Link {
            index: usize::try_from(v["index"].as_u64().unwrap()).unwrap(),
            offset: v["offset"].as_f64().unwrap(),
        },
        "centre-of-mass" => BodyFrame::CentreOfMass {
            masses: nums(&v["masses"]),
        },
        other => panic!("unknown frame {other}"),
    }
}

/// The chain a case describes.
fn chain_of<const NB: usize>(case: &Value) -> WheeledChain<NB> {
    let links = case["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| Link {
            length: l["length"].as_f64().unwrap(),
            wheel: (!l["wheel"].is_null()).then(|| Wheel {
                position: l["wheel"]["position"].as_f64().unwrap(),
                angle: l["wheel"]["angle"].as_f64().unwrap(),
            }),
        })
        .collect();
    WheeledChain::<NB>::from_links(links, frame_of(&case["frame"])).unwrap()
}

/// Largest errors of one case: `[A, dA, bracket]`.
fn connection_errors<const NB: usize>(case: &Value) -> [f64; 3] {
    let chain = chain_of::<NB>(case);
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let want_pairs: Vec<(usize, usize)> = case["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = nums(p);
            (p[0] as usize - 1, p[1] as usize - 1)
        })
        .collect();
    assert_eq!(pairs, want_pairs);
    let mut worst = [0.0f64; 3];
    let points = case["points"].as_array().unwrap();
    assert!(!points.is_empty());
    for p in points {
        let b = array::<NB>(&p["shape"]);
        let a = chain.connection_at(b).unwrap();
        let jac = chain.jacobian(b).unwrap();
        // A, row by row, from both routes
        let a_rows: Vec<f64> = (0..3)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|(i, k)| a[(i, k)])
            .collect();
        let j_rows: Vec<f64> = (0..3)
            .flat_map(|i| (0..NB).map(move |k| (i, k)))
            .map(|(i, k)| jac.value[(i, k)])
            .collect();
        let want_a = flat(&p["A"]);
        let e_a = rel_err(&a_rows, &want_a).max(rel_err(&j_rows, &want_a));
        let mut da = Vec::new();
        let mut da_jac = Vec::new();
        let mut br = Vec::new();
        for &(i, j) in &pairs {
            da.extend(chain.exterior_derivative_pair(b, i, j).unwrap().iter());
            da_jac.extend(jac.pair(i, j).iter());
            br.extend(jac.bracket(i, j).iter());
            // the antisymmetric counterpart
            let back = chain.exterior_derivative_pair(b, j, i).unwrap();
            let fwd = jac.pair(i, j);
            assert!((back + fwd).amax() <= 1e-15 * fwd.amax().max(1.0), "{b:?} ({i}, {j})");
        }
        let want_da = flat(&p["dA"]);
        let e_da = rel_err(&da, &want_da).max(rel_err(&da_jac, &want_da));
        let e_br = rel_err(&br, &flat(&p["bracket"]));
        for (w, e) in worst.iter_mut().zip([e_a, e_da, e_br]) {
            *w = w.max(e);
        }
        assert!(
            e_a <= CONNECTION_TOL && e_da <= CONNECTION_TOL && e_br <= CONNECTION_TOL,
            "{} at {b:?}: relative errors A {e_a:e}, dA {e_da:e}, bracket {e_br:e}\n  A {a}\n  oracle {}",
            case["name"],
            p["A"]
        );
    }
    worst
}

fn joints(case: &Value) -> u64 {
    case["joints"].as_u64().unwrap()
}

#[test]
fn connection_exterior_derivatives_and_brackets_match_the_chain_oracle() {
    let data = reference();
    let cases = data["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "four-link-snake",
            "five-link-offset-frame",
            "six-link-centre-of-mass",
            "three-link-snake"
        ]
    );
    for c in cases {
        let worst = match joints(c) {
            2 => connection_errors::<2>(c),
            3 => connection_errors::<3>(c),
            4 => connection_errors::<4>(c),
            5 => connection_errors::<5>(c),
            n => panic!("{n} joints"),
        };
        eprintln!(
            "{}: max relative error A {:.1e}, dA {:.1e}, bracket {:.1e}",
            c["name"].as_str().unwrap(),
            worst[0],
            worst[1],
            worst[2]
        );
    }
}

/// The case's gaits reconstructed, with the largest relative error.
fn gait_errors<const NB: usize>(case: &Value) -> f64 {
    let chain = chain_of::<NB>(case);
    let mut worst = 0.0f64;
    for g in case["gaits"].as_array().unwrap() {
        let gait = FourierGait::harmonic(
            array::<NB>(&g["center"]),
            array::<NB>(&g["amplitude"]),
            array::<NB>(&g["phases"]),
            g["omega"].as_f64().unwrap(),
        )
        .unwrap();
        let out = reconstruct(&chain, &gait, &OdeOptions::with_tolerances(1e-12, 1e-15)).unwrap();
        assert!(out.crossings.is_empty(), "the oracle's gaits avoid the singular set");
        let got: [f64; 3] = out.displacement.into();
        let want = nums(&g["displacement"]);
        let e = rel_err(&got, &want);
        assert!(e <= GAIT_TOL, "{}: {got:?} vs {want:?} ({e:e})", case["name"]);
        worst = worst.max(e);
    }
    worst
}

#[test]
fn gait_displacements_match_the_chain_oracle() {
    let data = reference();
    let mut gaits = 0;
    for c in data["cases"].as_array().unwrap() {
        gaits += c["gaits"].as_array().unwrap().len();
        let worst = match joints(c) {
            2 => gait_errors::<2>(c),
            3 => gait_errors::<3>(c),
            4 => gait_errors::<4>(c),
            5 => gait_errors::<5>(c),
            n => panic!("{n} joints"),
        };
        if !c["gaits"].as_array().unwrap().is_empty() {
            eprintln!(
                "{}: max relative error of the displacement {worst:.1e}",
                c["name"].as_str().unwrap()
            );
        }
    }
    assert!(gaits >= 3);
}

#[test]
fn curvature_slice_of_the_four_link_snake_matches_the_chain_oracle() {
    let data = reference();
    let c = case(&data, "four-link-snake");
    let chain = chain_of::<3>(c);
    let cv = &c["curvature"];
    let slice: Vec<usize> = nums(&cv["slice"]).iter().map(|k| *k as usize - 1).collect();
    let mut point = [0.0; 3];
    for (k, v) in cv["fix"].as_object().unwrap() {
        point[k.parse::<usize>().unwrap() - 1] = v.as_f64().unwrap();
    }
    let s = Slice::new(&chain, [slice[0], slice[1]], point).unwrap();
    let mut worst = 0.0f64;
    let points = cv["points"].as_array().unwrap();
    assert_eq!(points.len(), 25);
    for p in points {
        let b = array::<2>(&p["shape"]);
        let d = s.exterior_derivative(b).unwrap();
        let e = rel_err(&[-d[0], -d[1], -d[2]], &nums(&p["neg_dA"]));
        assert!(e <= CONNECTION_TOL, "{b:?}: {d} vs {} ({e:e})", p["neg_dA"]);
        worst = worst.max(e);
    }
    eprintln!("four-link slice: max relative error of −dA {worst:.1e}");
}

#[test]
fn the_four_link_robot_file_builds_the_oracles_chain() {
    let data = reference();
    let c = case(&data, "four-link-snake");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(c["robot_file"].as_str().unwrap());
    let text = std::fs::read_to_string(&path).unwrap();
    let Robot::Chain(spec) = parse(&text).unwrap() else {
        panic!("{} is not a kinematic chain", path.display())
    };
    assert_eq!(spec.joints(), 3);
    let from_file = spec.chain::<3>().unwrap();
    assert_eq!(from_file, chain_of::<3>(c));
    // and so the same connection, to the last bit
    let b = array::<3>(&c["points"][0]["shape"]);
    assert_eq!(
        from_file.connection_at(b).unwrap(),
        chain_of::<3>(c).connection_at(b).unwrap()
    );
}

/// A robot file describing a case (written from the case's description).
fn robot_file(case: &Value) -> String {
    let frame = &case["frame"];
    let com = frame["kind"] == "centre-of-mass";
    let mut text = String::from("kind = \"kinematic-chain\"\n");
    for (i, l) in case["links"].as_array().unwrap().iter().enumerate() {
        text += &format!("[[links]]\nlength = {:?}\n", l["length"].as_f64().unwrap());
        if com {
            text += &format!("mass = {:?}\n", frame["masses"][i].as_f64().unwrap());
        }
        if !l["wheel"].is_null() {
            text += &format!(
                "wheel = {{ position = {:?}, angle = {:?} }}\n",
                l["wheel"]["position"].as_f64().unwrap(),
                l["wheel"]["angle"].as_f64().unwrap()
            );
        }
    }
    text += &match frame["kind"].as_str().unwrap() {
        "link1" => "[frame]\nkind = \"link\"\nlink = 1\n".to_string(),
        "link" => format!(
            "[frame]\nkind = \"link\"\nlink = {}\noffset = {:?}\n",
            frame["index"].as_u64().unwrap() + 1,
            frame["offset"].as_f64().unwrap()
        ),
        _ => "[frame]\nkind = \"centre-of-mass\"\n".to_string(),
    };
    text
}

fn same_chain_from_a_robot_file<const NB: usize>(case: &Value) {
    let text = robot_file(case);
    let Robot::Chain(spec) = parse(&text).unwrap() else {
        panic!("not a kinematic chain:\n{text}")
    };
    assert_eq!(spec.chain::<NB>().unwrap(), chain_of::<NB>(case), "{text}");
}

#[test]
fn every_case_is_the_chain_its_robot_file_describes() {
    // robot files number links from 1, frames offset along the link, masses per link
    let data = reference();
    for c in data["cases"].as_array().unwrap() {
        match joints(c) {
            2 => same_chain_from_a_robot_file::<2>(c),
            3 => same_chain_from_a_robot_file::<3>(c),
            4 => same_chain_from_a_robot_file::<4>(c),
            5 => same_chain_from_a_robot_file::<5>(c),
            n => panic!("{n} joints"),
        }
    }
}

#[test]
fn the_chain_oracle_agrees_with_the_three_link_oracle_where_they_overlap() {
    let data = reference();
    let three = case(&data, "three-link-snake");
    let snake: Value = serde_json::from_str(include_str!("../oracle/snake_reference.json")).unwrap();
    let mut matched = 0;
    for p in three["points"].as_array().unwrap() {
        let want = snake["connections"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["frame"] == "link1" && nums(&c["lengths"]) == [1.0; 3] && c["shape"] == p["shape"])
            .unwrap();
        assert!(rel_err(&flat(&p["A"]), &flat(&want["A"])) <= 1e-15);
        assert!(rel_err(&flat(&p["dA"]), &nums(&want["dA"])) <= 1e-15);
        assert!(rel_err(&flat(&p["bracket"]), &nums(&want["bracket"])) <= 1e-15);
        matched += 1;
    }
    assert!(matched >= 6);
    let g = &three["gaits"][0];
    let want = snake["gaits"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["center"] == g["center"] && w["amplitude"] == g["amplitude"])
        .unwrap();
    assert_eq!(nums(&g["phases"]), [0.0, want["phase"].as_f64().unwrap()]);
    assert!(rel_err(&nums(&g["displacement"]), &nums(&want["displacement"])) <= 1e-14);
}
