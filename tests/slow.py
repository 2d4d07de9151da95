"""The tests left out of the fast run (``pytest -m "not slow"``, README "Running the tests"):
those that took 1 s or more of wall time each (setup, call and teardown) in a run of the
whole suite (``pytest --durations=0``) on a busy 2-core machine, but the architecture
checks (``test_architecture.py``, a second each: the layers' guard every change needs),
and the modules whose shared fixtures take that long: studies on the real recordings,
whole reports and the browser, killed and resumed studies, worker processes, the fuzzer's
longer properties, scikit-learn's estimator checks.

``conftest.py`` marks them ``slow``; ``tests/test_slow_marks.py`` checks that every name
here is a test of its file, so that a renamed test cannot silently join the fast run.
"""

from __future__ import annotations

#: whole modules: their module- or session-scoped fixtures (a study, a whole report) are
#: most of their time, paid by whichever of their tests runs first
SLOW_MODULES: tuple[str, ...] = (
    "execution/test_dask_lost_worker.py",
    "cli/test_finished_job.py",
    "experiments/test_complete_outputs.py",
    "experiments/test_forecast_study.py",
    "experiments/test_forecast_truth.py",
    "experiments/test_planning.py",
    "experiments/test_sensitivity.py",
    "experiments/test_study_identity.py",
    "experiments/test_study_real.py",
    "report/test_forecast_section.py",
    "report/test_report_browser.py",
    "report/test_report_build.py",
    "report/test_report_reader.py",
    "report/test_sensitivity_section.py",
    "report/test_unseen_section.py",
    "cli/test_plot_cli.py",
    "report/test_plot_browser.py",
    "evaluation/test_cross_task_study.py",
)
#: single tests, by the file that holds them
SLOW_TESTS: dict[str, tuple[str, ...]] = {
    "experiments/test_plots.py": (
        "test_a_width_learned_per_row_draws_no_band_around_the_rollout_and_says_why",
    ),
    "test_examples.py": (
        "test_the_trust_table_script_reads_coverage_flags_and_auroc_off_a_predictions_csv",
    ),
    "experiments/test_fitted_across.py": (
        "test_a_learned_scale_widens_the_intervals_where_the_noise_is_larger",
        "test_the_difficult_flag_fires_at_its_level_and_on_the_noisy_rows",
        "test_a_learned_scale_survives_the_model_file",
        "test_a_streamed_row_gets_the_interval_score_and_flags_of_predict_interval",
    ),
    "analysis/test_analysis_scores.py": ("test_scores_of_the_synthetic_study",),
    "analysis/test_ranking_tests.py": ("test_the_study_cells_are_the_blocks",),
    "analysis/test_uncertainty.py": (
        "test_hierarchical_intervals_cover_the_known_mean_in_about_the_nominal_share",
        "test_headline_intervals_leave_the_scores_unchanged_and_pair_the_algorithms",
        "test_skill_intervals_surround_the_skill_table_and_keep_its_columns",
        "test_the_summary_gains_intervals_and_keeps_every_key",
    ),
    "analysis/test_unseen.py": (
        "test_a_leave_one_task_out_study_reports_the_median_over_the_left_out_tasks",
    ),
    "cli/test_conventions.py": (
        "test_data_info_json_holds_the_published_counts",
        "test_study_json_is_the_summary_file",
        "test_data_quality_lists_either_way",
        "test_each_v_says_more_and_q_says_nothing",
        "test_python_dash_m_runs_the_command",
    ),
    "cli/test_data_cli.py": ("test_data_info_lists_participants_and_tasks",),
    "cli/test_data_flag.py": ("test_a_relative_folder_in_a_config_is_relative_to_the_config_file",),
    "cli/test_help_text.py": ("test_out_reads_path_in_every_command",),
    "cli/test_narrow_terminal.py": ("test_data_quality_at_80_columns_keeps_every_word_whole",),
    "cli/test_piped_output.py": ("test_data_fetch_through_a_pipe_keeps_each_path_whole",),
    "cli/test_progress.py": (
        "test_a_study_announces_each_step_before_its_units_and_counts_reused_ones",
    ),
    "cli/test_shutdown_and_quiet.py": (
        "test_the_dask_backend_is_quiet_under_q",
        "test_sigterm_leaves_no_lock_pid_and_no_leaked_semaphore",
    ),
    "cli/test_unexpected_errors.py": (
        "test_a_sigterm_stops_a_program_that_runs_a_command_in_process",
    ),
    "data/test_bad_inputs.py": (
        "test_a_bad_processed_file_is_one_line_naming_file_row_and_column",
    ),
    "data/test_checksum_cache_heals.py": (
        "test_a_study_rerun_after_an_edit_with_the_time_put_back_computes_again",
    ),
    "data/test_device_checks.py": (
        "test_a_task_shorter_than_its_averaged_trials_is_named_in_the_label",
    ),
    "data/test_device_row.py": ("test_random_rows_near_the_bounds_agree",),
    "data/test_download.py": ("test_corrupted_download_is_an_error_naming_the_file",),
    "data/test_folder_study.py": (
        "test_a_folder_of_pearl_copies_gives_exactly_pearls_numbers",
        "test_a_file_in_radians_gives_pearls_numbers_to_rounding",
        "test_editing_one_value_recomputes_only_that_participants_units",
    ),
    "data/test_quality.py": (
        "test_real_files_load_without_errors",
        "test_real_participant3_biceps_is_dead_in_four_tasks",
        "test_cli_json_lists_the_findings_and_exits_0",
        "test_cli_table_and_severity_filter",
    ),
    "data/test_synthetic.py": (
        "test_broad_task_transfers_better_than_narrow_task",
        "test_true_dynamics_is_exact_without_noise",
        "test_offline_download_error_names_both_ways_out",
    ),
    "evaluation/test_conformal.py": (
        "test_linear_system_intervals_cover_their_level_at_the_noise_width",
        "test_intervals_leave_every_other_number_of_a_study_as_it_was",
        "test_the_ood_flag_is_rare_on_the_home_task_and_certain_far_from_it",
        "test_synthetic_myopro_intervals_of_the_true_dynamics_match_its_noise",
    ),
    "evaluation/test_protocol.py": (
        "test_cross_task_matrix_shows_the_known_structure",
        "test_averaging_changes_only_the_averaged_r2_and_needs_no_refit",
        "test_the_output_directory_is_not_part_of_a_unit",
        "test_training_restriction_is_a_seeded_subsample_and_the_summary_says_so",
        "test_tuning_cap_compares_the_candidates_on_seeded_subsamples_of_the_inner_folds",
    ),
    "evaluation/test_residual_study.py": (
        "test_a_synthetic_residual_study_runs_direct_and_rollout",
        "test_a_correction_learnt_where_constant_velocity_is_exact_adds_nothing",
    ),
    "evaluation/test_splitter_folds.py": (
        "test_a_kfold_object_gives_the_numbers_of_contiguous_folds",
    ),
    "evaluation/test_training_few_shot.py": ("test_fold_bootstrap_interval_of_the_smallest_n",),
    "evaluation/test_training_sets.py": (
        "test_lwpr_adapts_online_like_a_hand_run_partial_fit",
        "test_few_shot_refits_on_the_first_shots_and_scores_the_rest",
        "test_few_shot_adapts_online_beside_refitting",
        "test_cross_participant_study_scores_the_new_participant_with_the_others_models",
        "test_pooling_a_distant_task_rescues_nearest_neighbours_on_it",
        "test_cross_participant_with_shots_of_the_new_participant",
        "test_pooled_study_scores_equal_a_hand_run_kfold",
    ),
    "evaluation/test_training_synthetic.py": (
        "test_leave_one_task_out_beats_the_best_single_task_on_the_held_out_task",
    ),
    "evaluation/test_unit_keys.py": (
        "test_the_same_config_gets_the_same_keys_in_another_process",
        "test_an_upgraded_library_recomputes_and_the_rerun_says_why",
    ),
    "evaluation/test_verified_units.py": (
        "test_a_damaged_unit_is_rejected_by_path_and_recomputed_to_a_clean_table",
        "test_a_unit_a_study_computes_twice_itself_is_told_from_another_studys",
        "test_a_unit_computed_twice_keeps_the_first_file_and_is_counted",
        "test_unit_files_carry_their_schema_and_the_checksum_of_their_content",
        "test_verify_lists_every_bad_unit_and_the_cli_exits_4",
    ),
    "execution/test_bounded_resources.py": (
        "test_a_study_at_j_100000_runs_two_workers_and_says_so_in_one_line",
        "test_the_estimate_bounds_the_samples_built_within_a_fifth",
    ),
    "execution/test_no_main_guard.py": (
        "test_a_script_without_a_main_guard_runs_once_and_matches_the_serial_run",
    ),
    "experiments/test_analysis_cache.py": (
        "test_a_changed_table_resampling_or_code_computes_them_again",
        "test_a_rerun_reads_the_analyses_and_writes_the_same_summary",
    ),
    "experiments/test_applied.py": (
        "test_streamed_predictions_are_the_frame_predictions",
        "test_the_examples_of_the_methods_run_as_written",
    ),
    "experiments/test_bad_runs.py": (
        "test_two_studies_sharing_a_store_at_once_give_the_results_of_one",
        "test_a_fit_that_fails_in_a_worker_stops_the_study_with_its_own_error",
        "test_sizes_larger_than_every_task_are_stated_in_the_label",
        "test_a_unit_file_that_is_empty_or_not_utf8_is_recomputed",
        "test_a_disk_full_at_the_end_changes_nothing_and_a_rerun_finishes",
        "test_force_removes_the_old_studys_sensitivity_grid",
        "test_a_first_run_stopped_by_a_full_disk_resumes_in_its_own_leftovers",
        "test_the_cli_reports_a_full_disk_in_one_line_exit_2",
    ),
    "experiments/test_changed_inputs.py": (
        "test_a_changed_recording_is_named_with_the_units_computed_again",
        "test_a_rerun_of_unchanged_data_names_no_change_and_gives_the_same_table",
    ),
    "experiments/test_choice.py": (
        "test_changing_the_held_out_task_leaves_its_choice_and_inner_scores_unchanged",
        "test_each_held_out_task_gets_one_choice_by_the_inner_scores",
    ),
    "experiments/test_fitted.py": (
        "test_a_saved_model_predicts_what_the_fitted_one_does",
        "test_on_one_task_the_tuning_is_the_studys",
    ),
    "experiments/test_fitted_intervals.py": (
        "test_the_fitted_linear_models_intervals_cover_new_samples_at_the_noise_width",
    ),
    "experiments/test_main_job.py": (
        "test_the_answer_is_written_beside_the_study_and_joins_its_summary",
        "test_the_main_job_imports_no_library_it_does_not_use",
    ),
    "experiments/test_model_files.py": ("test_the_documented_exogen_types_are_the_files_own",),
    "experiments/test_own_models.py": (
        "test_a_registered_model_scores_as_the_same_model_built_in",
    ),
    "experiments/test_resume.py": (
        "test_killed_study_resumes_to_the_uninterrupted_table",
        "test_dask_backend_gives_the_joblib_numbers",
        "test_same_config_and_seed_give_identical_numbers_with_any_number_of_workers",
    ),
    "experiments/test_safe_folders.py": (
        "test_killing_the_study_leaves_no_worker_processes",
        "test_killing_the_study_as_its_workers_start_leaves_none",
        "test_a_second_study_into_a_busy_folder_is_refused_naming_the_lock",
        "test_force_replaces_the_tables_and_removes_the_old_report",
        "test_a_study_failing_as_it_writes_leaves_the_previous_tables_whole",
        "test_an_interrupted_study_keeps_its_folder_and_releases_the_lock",
        "test_a_rerun_of_the_same_config_resumes_whatever_its_run_options",
    ),
    "experiments/test_study_quality.py": ("test_quality_findings_of_the_used_files_are_written",),
    "experiments/test_unseen_real.py": (
        "test_the_summary_and_the_first_finding_are_the_median_of_the_unseen_cells",
    ),
    "models/test_estimator_checks.py": ("test_sklearn_compatible",),
    "models/test_gpr.py": (
        "test_a_fit_learns_scikit_learns_kernel_and_predictions",
        "test_a_refit_on_other_rows_of_the_same_count_reads_its_own_distances",
        "test_likelihood_and_gradient_are_scikit_learns",
    ),
    "models/test_lwpr.py": ("test_sklearn_estimator_checks",),
    "models/test_registry.py": (
        "test_each_model_predicts_later_samples_better_than_the_training_mean",
    ),
    "models/test_regressors_fit.py": (
        "test_learns_a_smooth_function_but_not_noise",
        "test_any_input_and_output_width",
    ),
    "models/test_scalable.py": (
        "test_sparse_gpr_is_the_exact_gpr_when_nothing_is_approximated",
        "test_nystroem_svr_with_every_row_inducing_matches_the_kernel_svr",
    ),
    "preprocess/test_imu_timing.py": ("test_real_files_interpolated_lines_and_elbow_alignment",),
    "preprocess/test_kalman.py": ("test_the_module_imports_and_filters_without_filterpy",),
    "preprocess/test_pipeline.py": (
        "test_unscented_filter_agrees_on_the_first_rows_of_larger_files",
        "test_unscented_filter_agrees_on_whole_files",
    ),
    "preprocess/test_preprocess_cli.py": (
        "test_check_processing_passes_on_the_real_files",
        "test_check_processing_fails_when_the_tolerance_is_below_rounding",
        "test_process_never_overwrites_a_raw_recording",
        "test_process_writes_the_published_rows",
    ),
    "preprocess/test_reproduction.py": ("test_every_available_model_file_is_reproduced",),
    "report/test_few_shot_section.py": (
        "test_a_few_shot_study_has_the_section_with_a_row_per_task_pair",
        "test_a_study_without_shots_has_no_few_shot_section",
    ),
    "report/test_own_data_report.py": (
        "test_a_pearl_study_keeps_it",
        "test_a_study_of_other_data_has_no_comparison_with_the_paper",
    ),
    "report/test_planning_section.py": ("test_the_section_shows_the_figure_table_and_conclusion",),
    "report/test_report_cli.py": ("test_report_command_writes_the_report",),
    "report/test_report_figures.py": (
        "test_graphs_one_panel_per_algorithm_edges_labelled_negative_dashed",
        "test_missing_algorithm_is_simply_absent",
    ),
    "report/test_report_guards.py": (
        "test_a_threshold_outside_0_to_100_is_refused",
        "test_the_pearl_caveats_are_left_out_of_another_datasets_report",
    ),
    "report/test_threshold_section.py": (
        "test_with_edges_above_the_threshold_fig5_is_drawn",
        "test_the_sweep_is_drawn_whether_or_not_a_transfer_reaches_the_threshold",
        "test_when_no_transfer_reaches_it_a_sentence_replaces_the_empty_panels",
    ),
    "report/test_timing_section.py": ("test_the_figure_and_its_caption_state_the_extremes",),
    "report/test_trust_section.py": (
        "test_a_study_without_intervals_has_no_trust_section",
        "test_a_study_with_intervals_has_the_section_and_its_finding",
    ),
    "samples/test_build.py": ("test_real_samples_never_cross_a_segment",),
    "store/test_identity.py": (
        "test_a_changed_function_body_changes_the_keys_of_the_units_that_run_it",
        "test_a_docstring_or_comment_edit_anywhere_keeps_every_key",
    ),
    "test_fuzz.py": (
        "test_any_config_document_loads_or_is_a_config_error",
        "test_any_command_line_succeeds_or_says_one_line",
        "test_an_edited_model_file_loads_and_predicts_or_is_a_data_error",
        "test_a_mutated_example_config_loads_or_is_a_config_error",
        "test_any_processed_file_loads_or_is_a_data_error",
        "test_any_raw_model_recording_loads_or_is_a_data_error",
    ),
    "test_notebook_doc.py": ("test_the_notebook_page_runs_as_written",),
    "test_public_examples.py": ("test_its_examples_run_as_written",),
    "test_readme_commands.py": ("test_every_readme_command_runs_as_written",),
    "test_readme_python.py": ("test_the_python_section_runs",),
    "evaluation/test_cross_task.py": (
        "test_cross_task_intervals_cover_new_tasks_at_the_level",
        "test_the_learned_width_follows_the_known_scale",
        "test_the_difficulty_flag_fires_at_its_level_on_rows_like_the_members",
    ),
}


def is_slow(module: str, test: str) -> bool:
    """Whether ``test`` of ``module`` (its path below ``tests/``) is slow."""
    return module in SLOW_MODULES or test in SLOW_TESTS.get(module, ())
