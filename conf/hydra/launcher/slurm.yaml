# A sweep on a SLURM cluster, one array task per job (hydra-submitit-launcher):
#   python -m mazebot_lab -m hydra/launcher=slurm hydra.launcher.partition=NAME +experiment=...
# Edit the keys below for your cluster (or override them on the command line); every other key
# of the plugin's `submitit_slurm` config applies too (qos, constraint, additional_parameters).
# A run is single-threaded and needs well under 1 GB: ask for little, get scheduled sooner.
defaults:
  - submitit_slurm

partition: null          # your cluster's partition (`sinfo -s` lists them); null: its default
account: null            # the account jobs are charged to, if your cluster asks for one
timeout_min: 30          # minutes per job before SLURM ends it (a lab run takes seconds)
cpus_per_task: 1         # cores per job
mem_gb: 2                # GB per job
array_parallelism: 64    # jobs of the sweep running at once
# Commands run before each job, e.g. activating the environment the package is installed in.
setup: null              # e.g. ["source ~/mazebot_lab/.venv/bin/activate"]
