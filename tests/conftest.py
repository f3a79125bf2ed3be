"""Suite-wide test settings: the ``slow`` marker that ``make test-fast`` leaves out.

``make test`` runs every test, in parallel (pytest-xdist, one worker per core, each
test file on one worker: ``--dist loadfile``, so a module's fixtures and the structures
its tests compile are made once). ``make test-fast`` (the edit loop) runs the same
tests less those marked ``slow``: a test is slow when it is marked so
(``@pytest.mark.slow``), when one of its parameters is the compiled engine (each new
structure compiles for seconds), or when it is named in :data:`SLOW` (measured at a
second or more on a quiet 2-core machine). docs/develop.md "Tests" says how to write a
fast test.
"""

import resource
import time

import pytest

#: Tests (``file::function``, all of their parameters; or a whole ``file``) measured at
#: a second or more, their fixtures' setup included, in a full run on a quiet 2-core
#: machine with an empty numba cache; most compile a structure, run the reference
#: engine for long, start subprocesses (the docs site's build, a browser) or write a PDF.
SLOW = frozenset("""
tests/test_docs_site.py
tests/view/test_browser.py
tests/analysis/test_linear_analysis.py::test_operating_point_is_configuration_1_at_rest
tests/api/test_api_examples.py::test_example_runs
tests/bench/test_fused_engagement.py::test_same_catch_time_as_the_diagram
tests/bench/test_fused_examples.py::test_the_fused_example_is_the_diagram
tests/diagram/test_block_examples.py::test_digital_speed_loop_difference_shrinks_with_the_step
tests/diagram/test_block_examples.py::test_digital_speed_loop_equals_its_difference_equations
tests/diagram/test_block_examples.py::test_thermal_process_equals_an_independent_integration
tests/diagram/test_properties.py::test_generated_diagrams_keep_the_promise
tests/diagram/test_validation.py::test_composites_cannot_multiply_primitives_past_the_limit
tests/guidance/test_capture.py::test_a_torque_limit_saturates_the_applied_torque
tests/guidance/test_capture.py::test_compiled_and_python_engines_agree_on_each_law
tests/guidance/test_capture.py::test_every_grid_point_is_a_row
tests/guidance/test_capture.py::test_summary_and_limits_follow_from_the_rows
tests/primitives/test_differences.py::test_loop_engines_agree
tests/primitives/test_discrete.py::test_multi_rate_diagram_engines_agree
tests/primitives/test_functions.py::test_diagram_on_every_engine
tests/primitives/test_nonlinear.py::test_engines_agree
tests/primitives/test_tables.py::test_diagram_on_every_engine
tests/report/test_report.py::test_paper_table3_equals_reproduce
tests/report/test_report_expanded.py::test_expanded_engagement_is_placed_in_the_form_that_prints_larger
tests/sim/test_algebraic_loops.py::test_a_block_evaluated_in_and_after_its_loop
tests/sim/test_algebraic_loops.py::test_a_stop_condition_on_a_loop_state
tests/sim/test_algebraic_loops.py::test_example_compiled_equals_python
tests/sim/test_algebraic_loops.py::test_example_reference_agrees_with_python
tests/sim/test_algebraic_loops.py::test_example_with_a_state_is_the_closed_form
tests/sim/test_algebraic_loops.py::test_reference_engine_cli_solves_the_loop
tests/sim/test_algebraic_loops.py::test_two_loops_compiled_agrees_with_python
tests/sim/test_auto.py::test_a_structure_run_again_and_again_is_compiled
tests/sim/test_auto.py::test_auto_runs_python_first_then_compiled_from_the_cache
tests/sim/test_batch.py::test_a_diverging_case_keeps_its_infinite_and_nan_extremes
tests/sim/test_batch.py::test_each_case_of_a_batch_is_the_case_run_alone
tests/sim/test_codegen.py::test_editing_a_helper_recompiles
tests/sim/test_compiled.py::test_a_models_layout_and_runner_are_built_once_and_leave_the_model_alone
tests/sim/test_compiled.py::test_compiling_a_new_structure_is_announced_once
tests/sim/test_compiled.py::test_read_only_inputs_get_their_own_compiled_signature
tests/sim/test_engines.py::test_an_overflow_ends_every_engine_the_same_way
tests/sim/test_engines.py::test_overflow_at_the_start_is_a_clean_stop_without_warnings
tests/sim/test_fingerprint.py::test_the_fingerprint_follows_the_contents_not_the_place
tests/sim/test_paths.py::test_a_second_process_loads_the_compiled_code_from_the_cache
tests/sim/test_paths.py::test_compiled_and_python_agree_over_the_run
tests/sim/test_paths.py::test_reference_python_and_compiled_agree
tests/sim/test_rederive.py::test_a_derived_batch_is_each_case_run_alone
tests/sim/test_run.py::test_after_arms_the_condition_later
tests/sweep/test_sweep_capture_dask.py::test_a_capture_map_is_the_same_table_on_both_schedulers
tests/sweep/test_sweep_derived.py::test_derived_chunks_give_the_rows_of_runs_made_alone
tests/sweep/test_sweep_metrics.py::test_a_choice_of_diagrams
tests/sweep/test_sweep_metrics.py::test_batched_rows_equal_single_runs
tests/sweep/test_sweep_metrics.py::test_final_min_max_against_the_closed_form
tests/sweep/test_sweep_run.py::test_dask_gives_the_same_table
tests/system/test_headline_results.py::test_fast_path_agrees_with_the_reference_on_configuration_1
tests/test_cli.py::test_bench_json_has_the_issues_keys_and_consistent_figures
tests/test_cli.py::test_real_blocks_json_lists_every_type
tests/test_cli_properties.py::test_check_simulate_and_draw_keep_the_promise
tests/test_cli_properties.py::test_mutated_shipped_files_keep_the_promise
tests/test_cli_properties.py::test_step_and_bode_keep_the_promise
tests/test_cli_properties.py::test_the_compiled_engine_keeps_the_promise
tests/test_cli_regressions.py::test_a_huge_stop_time_is_sampled_or_refused_in_one_line
tests/test_cli_regressions.py::test_names_and_titles_at_their_limits_make_a_report
tests/test_cli_status.py::test_a_sweep_with_a_failed_run_exits_0_and_counts_it
tests/test_docs.py::test_the_block_type_example_runs_compiled
tests/test_wheel.py::test_every_command_runs_from_another_folder
tests/test_wheel.py::test_the_wheel_holds_the_data_and_imports_from_itself
""".split())


def pytest_addoption(parser):
    parser.addoption("--cpu-durations", type=int, default=None, metavar="N",
                     help="list the N tests of most CPU time (this process's and its "
                          "subprocesses', setup and teardown included; 0: all): on a "
                          "shared machine wall times mislead, CPU times much less")
    parser.addoption("--readme", action="store_true",
                     help="run the tests marked readme (README's commands as written, "
                          "from the installed wheel: minutes); `make readme`")


def _cpu_seconds() -> float:
    """CPU time of this process (every thread) and of its finished subprocesses (s)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if item.config.getoption("cpu_durations") is None:
        yield
        return
    started = _cpu_seconds()
    item.user_properties.append(("cpu_started", started))
    yield


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    if item.config.getoption("cpu_durations") is None or call.when != "teardown":
        return
    started = dict(item.user_properties).get("cpu_started")
    if started is not None:        # sent to the controller with the report under xdist
        outcome.get_result().user_properties.append(("cpu_s", _cpu_seconds() - started))


_CPU: dict = {}


def pytest_runtest_logreport(report):
    cpu = dict(report.user_properties).get("cpu_s")
    if report.when == "teardown" and cpu is not None:
        _CPU[report.nodeid] = cpu


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    count = config.getoption("cpu_durations")
    if count is None or not _CPU:
        return
    ranked = sorted(_CPU.items(), key=lambda kv: -kv[1])
    terminalreporter.write_sep("=", f"CPU time of the tests: {sum(_CPU.values()):.1f} s "
                                    f"in all, {len(_CPU)} tests")
    for nodeid, cpu in ranked[:count or None]:
        terminalreporter.write_line(f"{cpu:8.2f}s  {nodeid}")


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: compiles a structure or runs for a second or more; "
                   "`make test-fast` (-m 'not slow') leaves it out, `make test` runs it")
    config.addinivalue_line(
        "markers", "readme: runs the README's commands from the installed wheel; only "
                   "with --readme (`make readme`, which .ci/run calls after `make test`)")


def _compiled_parameter(item) -> bool:
    """Whether one of the test's parameters is the compiled engine."""
    callspec = getattr(item, "callspec", None)
    return callspec is not None and any(
        value == "compiled" for value in callspec.params.values()
        if isinstance(value, str))


def pytest_collection_modifyitems(config, items):
    if not config.getoption("readme"):
        left_out = [item for item in items if item.get_closest_marker("readme")]
        if left_out:
            config.hook.pytest_deselected(items=left_out)
            items[:] = [item for item in items if not item.get_closest_marker("readme")]
    for item in items:
        name = item.nodeid.split("[", 1)[0]
        if name in SLOW or name.split("::", 1)[0] in SLOW or _compiled_parameter(item):
            item.add_marker(pytest.mark.slow)
