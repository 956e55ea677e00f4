"""fwt_studies: the paper's studies: design space (Fig. 1, Table 1), linear analysis and the stability
boundary (Fig. 4, 6, 7, Table 2), the gain sweep and its optimum (Fig. 8: sweep_*, optimum), gust (Fig. 9),
the spar comparison and fatigue (Fig. 10, Table 3), the paper chain and its report (paper, report_numbers,
paper_report with templates/), bag analysis, and the node graph behind ``fwt run`` (graph_spec,
graph_process, node_logs, launcher).

The studies layer: may import the nodes (fwt_ros), fwt_compose, fwt_sim, fwt_env, fwt_controller and
fwt_config; only the command line (fwt_cli) imports it.
"""
