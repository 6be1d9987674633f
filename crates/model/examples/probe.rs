use model::*;
use std::time::Instant;
fn main() {
    let cfg = BridgeConfig::load(std::path::Path::new("configs/runyang.json")).unwrap();
    let bridge = Bridge::new(&cfg).unwrap();
    println!("{:?}", bridge.params);
    for m in model::modes::natural_modes(&bridge).iter().take(8) {
        println!(
            "{:?} {:?} {} {:.4} Hz k={}",
            m.field, m.symmetry, m.order, m.frequency_hz, m.wavenumber
        );
    }
    let none = model::absorber::AbsorberArray::empty();
    let fa = model::flutter::FlutterAnalysis::new(&bridge, &none);
    let t = Instant::now();
    let rep = fa
        .analyse(&model::flutter::speed_grid(0.0, 80.0, 0.5))
        .unwrap();
    println!("uncontrolled analyse {:?}", t.elapsed());
    for c in &rep.conditions {
        println!(
            "  {:.2} m/s {:.4} Hz {:?} {:?} {} share {:.3}",
            c.speed_m_s, c.frequency_hz, c.symmetry, c.dominant_field, c.mode, c.deck_share
        );
    }
    let d = DesignConfig::load(std::path::Path::new("configs/designs/ve-paper.json")).unwrap();
    let arr = d.build(&bridge).unwrap();
    let fa = model::flutter::FlutterAnalysis::new(&bridge, &arr);
    let t = Instant::now();
    let rep = fa
        .analyse(&model::flutter::speed_grid(0.0, 80.0, 0.5))
        .unwrap();
    println!("VE analyse {:?}", t.elapsed());
    for c in &rep.conditions {
        println!(
            "  {:.2} m/s {:.4} Hz {:?} {:?} {} share {:.3}",
            c.speed_m_s, c.frequency_hz, c.symmetry, c.dominant_field, c.mode, c.deck_share
        );
    }
    let grid = model::flutter::speed_grid(0.0, 80.0, 0.5);
    let t = Instant::now();
    let sp = fa.spectra(&grid).unwrap();
    println!("spectra {:?}", t.elapsed());
    let t = Instant::now();
    let _ = fa.track(&sp);
    println!("track {:?}", t.elapsed());
    let t = Instant::now();
    for &u in &grid {
        let _ = fa.max_growth_rate(u).unwrap();
    }
    println!("values only serial {:?}", t.elapsed());
    let t = Instant::now();
    let s = fa.lowest_flutter_speed(0.0, 80.0, 4.0).unwrap();
    println!("search {:?} {:?}", s, t.elapsed());
}
#[allow(dead_code)]
fn unused() {}
