//! `icepic scene`: print the built-in base-case scene as commented TOML (every key with its
//! default, unit, range and meaning), or with `--reference` the book's scene reference page.
//! Both come from the one table of `icepic_solver::scene::keys`.

use icepic_solver::Scene;

#[derive(clap::Args)]
pub struct SceneArgs {
    /// Print the scene reference as markdown (the book's docs/src/reference/scene.md) instead.
    #[arg(long)]
    reference: bool,
}

pub fn run(args: SceneArgs) -> i32 {
    if args.reference {
        print!("{}", Scene::reference_markdown());
    } else {
        print!("{}", Scene::default().commented_toml());
    }
    0
}
