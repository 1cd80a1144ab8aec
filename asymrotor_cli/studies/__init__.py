"""Running studies: many cases of one rotor, on this machine or a Dask cluster.

``case_store``  the append-only record of finished cases in the output folder,
                which makes a rerun resume where the last one stopped;
``engine``      Dask distributed: an embedded local cluster or an existing
                scheduler, batches of cases as tasks, results as they finish;
``runner``      one study from its definition to its cases and summary
                (:func:`~asymrotor_cli.studies.runner.run_study`).
"""
