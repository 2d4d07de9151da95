# exogen plan --config examples/plan.yaml: which tasks should a new patient record?
# A study config plus the planner's own block, 'plan:'; docs/plan.md describes each field.
# This file spells out the defaults of `exogen plan`: ridge on every valid sample with 2
# steps of history, predicting 250 ms ahead, scored against constant velocity on the tasks
# left unrecorded. For the paper's question instead: preset: paper and metric: r2 (and
# drop the forecasting fields). The planner sets the training sets itself; its intervals
# are the study's (field 'statistics').
preset: forecast
dataset: {name: pearl-myopro-2023}
algorithms: [ridge]
horizons: [5]
prediction: [direct]
references: [same_step]
statistics: {bootstrap: 1000, confidence: 0.95}
out: runs/plan
plan:
  metric: skill_vs_same_step   # | r2
  budget: [1, 2, 3, 4, 5]      # numbers of recorded tasks
  search: auto                 # | exhaustive | greedy
  max_exhaustive: 200
