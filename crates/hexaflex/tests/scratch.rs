use hexaflex::Model;
use hexaflex::sim::{Integrator, SimSettings, StepSize};
use hexaflex::verification::*;
#[test]
fn scratch() {
    let model = Model::athena();
    for (integ, spp) in [(Integrator::Rk4, 100.0), (Integrator::Exact, 100.0), (Integrator::Newmark, 100.0)] {
        let s = VerifySettings { sim: SimSettings { integrator: integ, step: StepSize::PerPeriod(spp), ..SimSettings::default() }, ..VerifySettings::default() };
        let t0 = std::time::Instant::now();
        let v = verify(&model, &s).unwrap();
        println!("{integ} {:?} pass={} checks={:?} maxP={:?} maxAll={:?} time {:?}", v.steps, v.pass(), v.checks(), v.max_errors(&[TermKind::Primary]), v.max_errors(&[TermKind::Primary, TermKind::Secondary]), t0.elapsed());
        for c in &v.cases { for o in &c.outputs { for t in &o.terms {
            println!("  {} {} {:?} f={:.7} A={:.6e} fe={:?} ae={:?} unexp={}", c.input, o.dof, t.kind, t.expected.frequency_hz, t.expected.amplitude, t.frequency_rel_error, t.amplitude_rel_error, o.unexpected.len());
        }}
        for s in &c.silent { if !s.pass { println!("  silent fail {:?}", s); } } }
    }
    let sys = hexaflex::LinearSystem::of_model(&model);
    let t0 = std::time::Instant::now();
    let c = convergence(&sys, &VerifySettings::default(), &CONVERGENCE_STEPS_PER_PERIOD).unwrap();
    for r in &c.rows { println!("{:?}", r); }
    println!("order {} amp order {} {:?}", c.observed_order, c.observed_amplitude_order, t0.elapsed());
}
