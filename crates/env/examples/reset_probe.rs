fn main() {
    let spec = include_str!("../../../python/aaria/specs/aaria-v0.json");
    let mut batch = aaria_env::Batch::new(spec, 1, 0).unwrap();
    for s in 0..200 {
        batch.reset(0, s).unwrap();
    }
    println!("{}", batch.obs[3]);
}
