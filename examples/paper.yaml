# The default study, written out: preset `paper` on the PeARL MyoPro 2023 recordings.
#   exogen study --config examples/paper.yaml
# Every field is optional; a field left out takes the preset's value (for the evaluation
# choices) or the default shown here. Command-line flags override this file.
# The `paper` preset is OUR INTERPRETATION of the paper's protocol (docs/protocol.md section 4.3).

preset: paper                 # paper | full

dataset:
  name: pearl-myopro-2023     # a registered dataset (exogen data info --dataset NAME)
  params: {}                  # parameters of its factory (none for PeARL)

participants: [1, 2, 3]       # null or omitted: every participant of the dataset
tasks: [H, V, LR, RL, E, P]   # null or omitted: every task of the dataset

# null or omitted: the six regressors (the references join them when `references` is set).
# A list of names, or a mapping name -> parameters overriding the registry's defaults
# (see `exogen models`). A parameter given here is fixed, never tuned.
algorithms:
  lwpr: {}                    # init_D is chosen by inner CV on each home task
  knn: {n_neighbors: 5, weight_power: 1.0}
  svr: {C: 1.0, epsilon: 0.1}
  xgboost: {}
  mlp: {hidden_layer_sizes: [100], max_iter: 500}
  gpr: {}

# ---- evaluation choices (the preset's values) -----------------------------------------
selection:
  kind: averaged_trials       # averaged_trials | all | subsample
  n_trials: 4                 # K: consecutive trials per task (also for trials.parquet)
  length: 250                 # L: points each trial is interpolated onto
  n: null                     # samples per task, for kind: subsample (seeded)
target: forward_delta         # forward_delta | backward_delta | next_state | next_all | delta_all
inputs: paper                 # paper | no_integrated_angles | a list of input columns
folds: contiguous             # contiguous (KFold without shuffling) | shuffled (seeded)
n_folds: 5
r2_averaging: uniform         # uniform | variance_weighted (a scoring choice: no refit)
max_train_samples: {}         # algorithm -> N: seeded subsample of each training fold
max_test_samples: null        # N: seeded subsample of each test set larger than N

tuning:
  inner_folds: 3              # contiguous inner folds on the home task only
  grids: {}                   # algorithm -> parameter -> candidates (replaces the registry's)
  max_train_samples: null     # N: seeded subsample of each inner training fold (full: 2000)

statistics:                   # the intervals of summary.json (docs/protocol.md section 6.5)
  bootstrap: 1000             # resamples, >= 1
  confidence: 0.95
  resample: participants_then_folds   # | folds | participants

training:                     # what each model trains on (docs/protocol.md section 5.5)
  kind: single                # | subsets (sizes) | leave_one_task_out | cross_participant | few_shot

# ---- running --------------------------------------------------------------------------
seed: 0                       # every random choice (shuffled folds, subsamples, models)
n_jobs: -1                    # parallel workers; -1: one per CPU
backend: joblib               # joblib (loky's local workers) | dask (needs the extra: pip install 'exogen[cluster]')
dask_address: null            # a running dask scheduler; null: a local cluster
out: runs/paper               # output directory
unit_store: null              # finished units; null: OUT/units (may be shared by studies)
csv: false                    # also write OUT/results.csv
