use super::*;
use crate::sampling::Pcg32;

/// A random function of `n` segments, with some exact zeros.
fn random_function(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = Pcg32::new(seed, 7);
    (0..n)
        .map(|_| {
            let x = rng.next_f32();
            if x < 0.2 {
                0.0
            } else {
                x * x * 10.0
            }
        })
        .collect()
}

/// Pearson's statistic of `counts` against the probabilities `p`, with its degrees of
/// freedom (cells of probability 0 must be empty, and are left out).
fn chi_square(counts: &[u64], p: &[f64]) -> (f64, usize) {
    let total: u64 = counts.iter().sum();
    let mut cells = 0;
    let statistic = counts
        .iter()
        .zip(p)
        .map(|(&c, &p)| {
            if p == 0.0 {
                assert_eq!(c, 0, "a cell of probability 0 was drawn");
                0.0
            } else {
                cells += 1;
                let e = p * total as f64;
                (c as f64 - e).powi(2) / e
            }
        })
        .sum();
    (statistic, cells - 1)
}

/// The 99.99th percentile of chi-square with `dof` degrees of freedom (Wilson and
/// Hilferty's cube-root approximation, within 1% there for 10 or more degrees).
fn chi_square_limit(dof: usize) -> f64 {
    let k = dof as f64;
    let z = 3.719; // the standard normal's 99.99th percentile
    k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3)
}

#[test]
fn segments_are_drawn_in_proportion_to_their_values() {
    let func = random_function(40, 1);
    let d = Distribution1D::new(&func);
    let total: f64 = func.iter().map(|&v| v as f64).sum();
    let p: Vec<f64> = func.iter().map(|&v| v as f64 / total).collect();
    let mut counts = vec![0u64; func.len()];
    let mut within_sum = 0.0f64;
    let mut rng = Pcg32::new(3, 1);
    let n = 400_000;
    for _ in 0..n {
        let (x, pdf, i) = d.sample_continuous(rng.next_f32());
        assert!((0.0..1.0).contains(&x));
        assert_eq!(i, segment_of(x, func.len()));
        assert_eq!(pdf, d.pdf(x));
        assert!((pdf as f64 - func[i] as f64 / (total / 40.0)).abs() < 1e-4 * pdf as f64);
        counts[i] += 1;
        within_sum += (x * 40.0 - i as f32) as f64;
    }
    let (chi2, dof) = chi_square(&counts, &p);
    assert!(
        chi2 < chi_square_limit(dof),
        "chi-square {chi2}, {dof} degrees"
    );
    // Uniform within a segment: the offset's mean is 1/2 (standard error 0.29 / sqrt(n)).
    let mean = within_sum / n as f64;
    assert!(
        (mean - 0.5).abs() < 5.0 * 0.29 / (n as f64).sqrt(),
        "{mean}"
    );
}

#[test]
fn the_density_integrates_to_one_and_matches_the_discrete_probabilities() {
    let func = random_function(17, 2);
    let d = Distribution1D::new(&func);
    let integral: f64 = (0..17).map(|i| d.pdf((i as f32 + 0.5) / 17.0) as f64).sum();
    assert!((integral / 17.0 - 1.0).abs() < 1e-5, "{integral}");
    let mean = func.iter().map(|&v| v as f64).sum::<f64>() / 17.0;
    assert!((d.integral() as f64 - mean).abs() < 1e-6 * mean);
    for i in 0..17 {
        let expected = d.pdf((i as f32 + 0.5) / 17.0) / 17.0;
        assert!((d.discrete_probability(i) - expected).abs() < 1e-6);
    }
    assert_eq!(d.discrete_probability(17), 0.0);
}

#[test]
fn the_indexed_search_finds_what_a_full_search_finds() {
    // Sizes around the index's stride, zero runs (flat steps) and values at the steps.
    let mut rng = Pcg32::new(11, 5);
    for n in [1, 2, 31, 32, 33, 63, 64, 65, 100, 1024] {
        let mut func = random_function(n, n as u64);
        for v in func.iter_mut().filter(|_| rng.next_f32() < 0.3) {
            *v = 0.0;
        }
        let mut cdf = vec![0.0; n + 1];
        fill_cdf(&func, &mut cdf);
        let coarse = coarse_of(&cdf);
        let mut us: Vec<f32> = cdf.clone();
        us.extend((0..200).map(|_| rng.next_f32()));
        us.extend([0.0, ONE_MINUS_EPSILON]);
        for u in us.into_iter().filter(|&u| u < 1.0) {
            assert_eq!(
                entries_at_or_below(&cdf, &coarse, u),
                cdf.partition_point(|&c| c <= u),
                "n = {n}, u = {u}"
            );
        }
    }
}

#[test]
fn inversion_maps_the_cdf_steps_to_the_segment_ends() {
    let d = Distribution1D::new(&[1.0, 3.0, 0.0, 4.0]);
    // cdf 0, 1/8, 1/2, 1/2, 1.
    assert_eq!(d.sample_continuous(0.0).0, 0.0);
    assert_eq!(d.sample_continuous(0.125).0, 0.25);
    assert_eq!(d.sample_continuous(0.5), (0.75, 4.0 / 2.0, 3));
    assert_eq!(d.sample_continuous(0.75).0, 0.875);
    assert!(d.sample_continuous(1.0).0 < 1.0);
    assert_eq!(d.sample_discrete(0.3), (1, 0.375));
}

#[test]
fn zero_segments_are_never_drawn_and_bad_values_count_as_zero() {
    let d = Distribution1D::new(&[0.0, f32::NAN, 2.0, -1.0, f32::INFINITY, 2.0, 0.0]);
    assert_eq!(d.func(), &[0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0]);
    let mut rng = Pcg32::new(5, 5);
    for _ in 0..10_000 {
        let (_, pdf, i) = d.sample_continuous(rng.next_f32());
        assert!(i == 2 || i == 5, "{i}");
        assert!((pdf - 3.5).abs() < 1e-5, "{pdf}");
    }
    // Every boundary value of u too.
    for u in [0.0, 0.5, ONE_MINUS_EPSILON, 1.0, -1.0, f32::NAN] {
        let (_, _, i) = d.sample_continuous(u);
        assert!(i == 2 || i == 5, "{u}: {i}");
    }
    assert_eq!(d.pdf(0.1), 0.0);
}

#[test]
fn a_zero_function_is_sampled_uniformly_with_a_consistent_density() {
    let d = Distribution1D::new(&[0.0; 5]);
    assert_eq!(d.integral(), 0.0);
    let (x, pdf, i) = d.sample_continuous(0.7);
    assert!((x - 0.7).abs() < 1e-6);
    assert_eq!((pdf, i), (1.0, 3));
    assert_eq!(d.pdf(0.2), 1.0);
    assert!((d.discrete_probability(2) - 0.2).abs() < 1e-7);
}

#[test]
fn the_2d_density_matches_its_samples() {
    let (nu, nv) = (9, 7);
    let mut func = random_function(nu * nv, 11);
    // A zero row and a zero column.
    func[2 * nu..3 * nu].fill(0.0);
    for j in 0..nv {
        func[j * nu + 4] = 0.0;
    }
    let d = Distribution2D::new(&func, nu, nv);
    let total: f64 = func.iter().map(|&v| v as f64).sum();
    let p: Vec<f64> = func.iter().map(|&v| v as f64 / total).collect();
    let mut counts = vec![0u64; nu * nv];
    let mut rng = Pcg32::new(8, 2);
    for _ in 0..500_000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let (x, pdf) = d.sample_continuous(u);
        assert!((0.0..1.0).contains(&x.x) && (0.0..1.0).contains(&x.y));
        let (i, j) = (segment_of(x.x, nu), segment_of(x.y, nv));
        assert!(j != 2 && i != 4, "a zero row or column was drawn: {i}, {j}");
        assert!((pdf - d.pdf(x)).abs() <= 1e-5 * pdf, "{pdf} {}", d.pdf(x));
        let expected = func[j * nu + i] as f64 * (nu * nv) as f64 / total;
        assert!((pdf as f64 - expected).abs() < 1e-4 * expected);
        counts[j * nu + i] += 1;
    }
    let (chi2, dof) = chi_square(&counts, &p);
    assert!(
        chi2 < chi_square_limit(dof),
        "chi-square {chi2}, {dof} degrees"
    );
    // The density integrates to 1 (midpoints are exact for a piecewise-constant one).
    let mut integral = 0.0f64;
    for j in 0..nv {
        for i in 0..nu {
            let c = Vec2::new((i as f32 + 0.5) / nu as f32, (j as f32 + 0.5) / nv as f32);
            integral += d.pdf(c) as f64;
        }
    }
    assert!(
        (integral / (nu * nv) as f64 - 1.0).abs() < 1e-5,
        "{integral}"
    );
    assert!((d.integral() as f64 - total / (nu * nv) as f64).abs() < 1e-5 * total);
}

#[test]
fn draws_taken_together_are_the_draws_taken_one_by_one() {
    let (nu, nv) = (70, 9);
    let d = Distribution2D::new(&random_function(nu * nv, 4), nu, nv);
    let mut rng = Pcg32::new(2, 2);
    let u: Vec<Vec2> = (0..37)
        .map(|_| Vec2::new(rng.next_f32(), rng.next_f32()))
        .chain([
            Vec2::ZERO,
            Vec2::splat(ONE_MINUS_EPSILON),
            Vec2::splat(f32::NAN),
        ])
        .collect();
    let mut out = vec![(Vec2::ZERO, 0.0); u.len()];
    d.sample_continuous_each(&u, &mut out);
    for (&u, &(p, pdf)) in u.iter().zip(&out) {
        let (q, want) = d.sample_continuous(u);
        assert_eq!(
            (p.x.to_bits(), p.y.to_bits(), pdf.to_bits()),
            (q.x.to_bits(), q.y.to_bits(), want.to_bits())
        );
    }
}

#[test]
fn a_zero_2d_function_is_uniform() {
    let d = Distribution2D::new(&[0.0; 6], 3, 2);
    let (x, pdf) = d.sample_continuous(Vec2::new(0.4, 0.9));
    assert!((x - Vec2::new(0.4, 0.9)).length() < 1e-6);
    assert_eq!(pdf, 1.0);
    assert_eq!(d.pdf(Vec2::new(0.1, 0.1)), 1.0);
    assert_eq!(d.integral(), 0.0);
}
