"""The experiments: many seeded robot runs against the service, and their summaries.

Modules: :mod:`~sim.experiments.runner` (the one worker-pool runner), :mod:`~sim.experiments.table_setting`
(the literature's table-setting experiments), :mod:`~sim.experiments.specialisation` (general vs
specialised plan) and :mod:`~sim.experiments.specialisation_plot` (its base-location heatmaps).
It imports :mod:`sim.robot` and :mod:`sim.vr`.
"""
__all__: list[str] = ["runner", "table_setting", "specialisation", "specialisation_plot"]
