fn main() {
    for name in ["P1", "P2", "P3"] {
        let t0 = std::time::Instant::now();
        let m = rebound_host::shape::builtin::model(name).unwrap();
        let r = &m.report;
        println!("{name}: major {:.1} minor {:.1} aspect {:.3} sph {:.3} n {} dmin/dmax {:.3} fill {:.3} off {:.3} {:?} {:.2}s", r.major_um, r.minor_um, r.aspect, r.sphericity, r.n_spheres, r.dmin_over_dmax, r.fill, r.centroid_offset_rel, r.stop, t0.elapsed().as_secs_f64());
    }
}
