//! ARX against ARMAX inside one search: the best of each structure and the equal-order
//! differences agree with the search table they are taken from.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use plantbench::ident::search::{search, SearchSpace, Selection};
use plantbench::ident::{Horizon, IdData, Structure};
use plantbench::record::structure_comparison::{compare_structures, structures_markdown};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// `y(t) = 0.8 y(t-1) + 0.5 u(t-1) + e(t) + 0.7 e(t-1)`: ARMAX(1, 1, 1, 1) with coloured
/// equation noise, the case where ARX is biased.
fn armax_record(n: usize, rng: &mut ChaCha8Rng) -> IdData {
    let (mut y, mut u) = (vec![0.0; n], vec![0.0; n]);
    let mut level = 1.0;
    let mut e_prev = 0.0;
    for t in 0..n {
        if rng.random_bool(0.2) {
            level = -level;
        }
        u[t] = level;
        let e: f64 = 0.3 * rng.sample::<f64, _>(StandardNormal);
        if t > 0 {
            y[t] = 0.8 * y[t - 1] + 0.5 * u[t - 1] + e + 0.7 * e_prev;
        }
        e_prev = e;
    }
    IdData::new("y", y, vec![("u".into(), u)], 1.0)
}

#[test]
fn bests_and_equal_order_differences_come_from_the_table() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let estimation = armax_record(2000, &mut rng);
    let validation = armax_record(1000, &mut rng);
    let space = SearchSpace {
        structures: vec![Structure::Arx, Structure::Armax],
        na: 1..=3,
        nb: 1..=3,
        nc: 1..=2,
        nd: 1..=1,
        nf: 1..=1,
        nk: 1..=1,
    };
    let result = search(
        &space,
        &estimation,
        &[validation],
        Selection::ValidationFit,
        Horizon::Simulation,
        &|| {},
    )
    .expect("search");
    let (bests, equal) = compare_structures(&result);
    let equal = equal.expect("both structures");
    println!("{}", structures_markdown(&bests, Some(&equal)));

    let best_fit = |s: Structure| {
        result
            .candidates
            .iter()
            .filter(|c| c.structure == s && c.estimate.is_ok())
            .map(|c| c.mean_validation_fit())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert_eq!(bests.len(), 2);
    assert_eq!(bests[0].structure, "ARX");
    assert_eq!(bests[1].structure, "ARMAX");
    assert_eq!(bests[0].candidates, 9);
    assert_eq!(bests[1].candidates, 18);
    assert_eq!(
        bests[0].validation_fit_percent,
        Some(best_fit(Structure::Arx))
    );
    assert_eq!(
        bests[1].validation_fit_percent,
        Some(best_fit(Structure::Armax))
    );

    // Every (na, nb, nk): the best ARMAX over nc minus the ARX, recomputed here.
    assert_eq!(equal.triples, 9);
    let mut diffs = Vec::new();
    for a in result
        .candidates
        .iter()
        .filter(|c| c.structure == Structure::Arx)
    {
        let m = result
            .candidates
            .iter()
            .filter(|c| {
                c.structure == Structure::Armax
                    && c.orders.na == a.orders.na
                    && c.orders.nb == a.orders.nb
                    && c.orders.nk == a.orders.nk
            })
            .map(|c| c.mean_validation_fit())
            .fold(f64::NEG_INFINITY, f64::max);
        diffs.push(m - a.mean_validation_fit());
    }
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    assert!((equal.mean_difference - mean).abs() < 1e-12);
    assert_eq!(
        equal.armax_better,
        diffs.iter().filter(|&&d| d > 0.0).count()
    );
    // The data are ARMAX: at the true orders ARMAX wins, and a converged PEM never has a
    // larger loss than the ARX it contains.
    assert_eq!(equal.loss_compared, 18);
    assert_eq!(equal.loss_not_worse, 18);
    let at = equal.at_armax_best.as_ref().expect("pair");
    assert!(at.difference > 0.0, "{at:?}");
}

#[test]
fn a_search_of_one_structure_adds_nothing() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let estimation = armax_record(500, &mut rng);
    let space = SearchSpace {
        structures: vec![Structure::Arx],
        na: 1..=2,
        nb: 1..=2,
        nc: 1..=1,
        nd: 1..=1,
        nf: 1..=1,
        nk: 1..=1,
    };
    let result = search(
        &space,
        &estimation,
        &[],
        Selection::Aic,
        Horizon::Simulation,
        &|| {},
    )
    .expect("search");
    let (bests, equal) = compare_structures(&result);
    assert!(bests.is_empty() && equal.is_none());
    assert_eq!(structures_markdown(&bests, None), "");
}
