//! The cluster scripts of tools/cluster/ on a real scheduler: slurm-sweep.sh on a one-node
//! Slurm cluster that tools/cluster/slurm-local.sh starts (`#[ignore]`d, run by .ci/run with
//! `--ignored`: it needs root, installs packages and writes /etc/slurm). tests/sweep/cluster.rs checks the same script against a
//! stand-in sbatch on any machine; the Kubernetes manifest is checked by
//! tools/cluster/validate-k8s.sh in CI, and k8s-sweep.sh against a stand-in kubectl here
//! (`k8s`).

mod k8s;
mod slurm;
