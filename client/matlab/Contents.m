% hevsize toolbox: Octave and MATLAB functions for the hevsize sizing service.
%
% They run the command-line client `hevsize` with --json (build target
% hevsize; $HEVSIZE_CLI or the PATH) and return its replies as structs,
% tables in MATLAB, struct arrays in Octave. Walkthrough:
% docs/tutorial/from-matlab.md.
%
% Connection
%   hevsize_options               - server, token, TLS, timeout, client path (session defaults)
%
% Designs and studies
%   hevsize_evaluate              - one design on the server (fuel [L/100 km], [g], constraints, trajectory)
%   hevsize_submit                - queue a study from a spec struct
%   hevsize_watch                 - wait for a study to finish; returns it with its result
%   hevsize_status                - a study's state, progress and result
%   hevsize_evaluations           - every evaluation of a study as a table
%
% Figures (to a new figure, or to a .png/.svg/.pdf file)
%   hevsize_plot_cycle            - speed [km/h] and gear over time [s]
%   hevsize_plot_operating_points - the engine's operating points on its BSFC map [g/kWh]
%   hevsize_plot_history          - each evaluation's objective and the best so far
%
% Errors: hevsize:badInput, hevsize:serverError, hevsize:unreachable,
% hevsize:studyFailed, hevsize:cliNotFound, hevsize:cliFailed.
