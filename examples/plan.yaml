# exogen plan --config examples/plan.yaml: which tasks should a new patient record?
# A study config (here preset paper on PeARL, two algorithms) plus the planner's own
# block, 'plan:'; docs/plan.md describes each field. The planner sets the training sets
# itself; its intervals are the study's (field 'statistics').
preset: paper
dataset: {name: pearl-myopro-2023}
algorithms: [knn, xgboost]
statistics: {bootstrap: 1000, confidence: 0.95}
out: runs/plan
plan:
  metric: r2                 # | skill_vs_same_step
  budget: [1, 2, 3, 4, 5]    # numbers of recorded tasks
  search: auto               # | exhaustive | greedy
  max_exhaustive: 200
