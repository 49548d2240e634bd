function load_run_test(run_dir, kind, figure_key, expected_value, columns, figures_dir, figures)
% LOAD_RUN_TEST  Checks matlab/load_run.m and plot_run.m on a run directory the suite made.
%
%   load_run_test(RUN_DIR, KIND, FIGURE_KEY, EXPECTED, COLUMNS, FIGURES_DIR, FIGURES)
%
%   Run by tests/e2e/matlab_load_run_test.cpp under octave-cli with the values the C++ side read:
%   the run's kind, one summary figure (FIGURE_KEY, dotted: 'attitude.settling_time_s') and its
%   value in summary.json, the column count of telemetry.csv, and the figure names plot_run must
%   write into FIGURES_DIR. Each failed check is an error(), so octave-cli exits non-zero.

  run = load_run(run_dir);
  for field = {'dir', 'name', 'kind', 'telemetry', 'units', 'summary', 'events', 'config'}
    check(isfield(run, field{1}), 'no field run.%s', field{1});
  end
  check(strcmp(run.kind, kind), 'kind %s, expected %s', run.kind, kind);

  keys = strsplit(figure_key, '.');
  value = getfield(run.summary, keys{:});
  check(isequal(value, expected_value), 'summary.%s is %.17g, summary.json holds %.17g', ...
        figure_key, value, expected_value);

  names = fieldnames(run.telemetry);
  check(numel(names) == columns, '%d telemetry columns, telemetry.csv has %d', numel(names), columns);
  check(strcmp(names{1}, 't_s') && strcmp(run.units.t_s, 's'), 'first column is not t_s [s]');
  rows = numel(run.telemetry.t_s);
  check(rows > 10 && all(structfun(@numel, run.telemetry) == rows), 'columns of unequal length');
  check(all(diff(run.telemetry.t_s) > 0), 't_s does not increase');
  check(isequal(fieldnames(run.units), names), 'units and telemetry name other columns');

  check(numel(run.events.t_s) > 0 && strcmp(run.events.source{1}, 'session'), ...
        'events.log: no session event first');
  check(all(ismember(run.events.level, {'INFO', 'WARN', 'ERROR'})), 'events.log: unknown level');
  check(~isempty(strfind(run.config.text, '[session]')), 'config.toml text not read');

  files = plot_run(run, figures_dir);
  check(numel(files) == numel(figures), '%d figures written, expected %d', numel(files), numel(figures));
  for k = 1:numel(figures)
    file = fullfile(figures_dir, [run.name '_' figures{k} '.png']);
    listing = dir(file);
    check(~isempty(listing) && listing.bytes > 1000, 'figure %s not written', file);
  end

  missing = fullfile(run_dir, 'no-such-run');
  try
    load_run(missing);
    check(false, 'load_run of a missing directory did not fail');
  catch failure
    check(~isempty(strfind(failure.message, missing)), 'error does not name the path: %s', ...
          failure.message);
  end
  fprintf('load_run_test: %s (%s) ok: %d rows x %d columns, %d events, %d figures\n', ...
         run.name, kind, rows, numel(names), numel(run.events.t_s), numel(files));
end

function check(condition, varargin)
  if ~condition
    error('load_run_test:failed', ['load_run_test: ' varargin{1}], varargin{2:end});
  end
end
