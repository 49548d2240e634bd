function files = plot_run(run, out_dir)
% PLOT_RUN  Draw the thesis-style figures of a run loaded by LOAD_RUN; optionally write PNGs.
%
%   plot_run(run)                 draws the figures (MATLAB or Octave with a display)
%   files = plot_run(run, OUT_DIR) draws them invisibly and writes one PNG per figure into
%                                 OUT_DIR (created if missing), named <run.name>_<figure>.png
%                                 so that the figures of several runs can share a folder and
%                                 the daemon's own PNGs in the run directory are never
%                                 overwritten; files is a cell array of the paths written.
%
%   The figures by run.kind:
%     rwa        attitude: Euler angles (3-2-1) vs time with the settling band of the
%                summary (attitude.band_deg), whole run and zoomed on the band;
%                wheels: wheel speeds and commanded armature voltages vs time
%     safe       position: X and Y on the table vs time with the target and the settling
%                band (position.band_m); path: the platform's path on the table, start and
%                target, equal axis scales
%     formation  errors: the relative-position errors x, y, z vs time with the converged
%                band (converged_band_m)
%
%   Headless: under octave-cli (no display) the figures go through gnuplot's own PNG
%   terminal (Debian packages octave, gnuplot-nox and fonts-freefont-otf, all in
%   scripts/install-deps.sh; no Ghostscript, no X server).
%
%   Example:
%     run = load_run('runs/safe_full-20261218T010203Z');
%     plot_run(run, 'figures');
%
%   See also LOAD_RUN.

  if nargin < 2
    out_dir = '';
  end
  if ~isempty(out_dir) && ~exist(out_dir, 'dir') && ~mkdir(out_dir)
    error('plot_run:out_dir', 'plot_run: cannot create %s', out_dir);
  end
  if is_octave()
    % Octave's CLI has gnuplot only: it works headless, and says it is discouraged.
    warning('off', 'Octave:gnuplot-graphics', 'local');
    warning('off', 'print:nogs', 'local');
  end
  switch run.kind
    case 'rwa'
      figures = {'attitude', @rwa_attitude; 'wheels', @rwa_wheels};
    case 'safe'
      figures = {'position', @safe_position; 'path', @safe_path};
    case 'formation'
      figures = {'errors', @formation_errors};
    otherwise
      error('plot_run:kind', 'plot_run: no figures for a run of kind "%s" (%s)', run.kind, run.dir);
  end
  files = {};
  for k = 1:size(figures, 1)
    fig = figure('Visible', visible(out_dir), 'Name', figures{k, 1});
    draw = figures{k, 2};
    draw(run);
    if ~isempty(out_dir)
      files{end + 1} = fullfile(out_dir, [run.name '_' figures{k, 1} '.png']);  %#ok<AGROW>
      write_png(fig, files{end});
      close(fig);
    end
  end
end

function rwa_attitude(run)
  t = run.telemetry.t_s;
  euler = [run.telemetry.euler_x_deg, run.telemetry.euler_y_deg, run.telemetry.euler_z_deg];
  band = run.summary.attitude.band_deg;
  zoom = {'', 4 * band};
  titles = {sprintf('Euler angles (3-2-1), settling %s in +-%g deg', ...
                    seconds_text(run.summary.attitude.settling_time_s), band), ...
            'Euler angles, zoom on the band'};
  for k = 1:2
    subplot(2, 1, k);
    plot(t, euler, 'LineWidth', 1.2);
    hold on;
    plot_band(t, 0, band);
    hold off;
    grid on;
    if ~isempty(zoom{k})
      ylim([-zoom{k}, zoom{k}]);
    end
    ylabel('angle [deg]');
    if k == 1
      run_title(run, 'RWA attitude', titles{k});
    else
      title(titles{k}, 'Interpreter', 'none');
    end
    legend('x (roll)', 'y (pitch)', 'z (yaw)', sprintf('+-%g deg band', band), ...
           'Location', 'northeast');
  end
  xlabel('time [s]');
end

function rwa_wheels(run)
  t = run.telemetry.t_s;
  quantities = {'wheel_speed_%d_rad_s', 'Wheel speeds (measured)', 'speed [rad/s]'; ...
                'voltage_cmd_%d_V', 'Commanded armature voltages', 'voltage [V]'};
  wheels = numel(wheel_columns(run, quantities{1, 1}));
  for k = 1:2
    subplot(2, 1, k);
    columns = wheel_columns(run, quantities{k, 1});
    values = zeros(numel(t), numel(columns));
    for w = 1:numel(columns)
      values(:, w) = run.telemetry.(columns{w});
    end
    plot(t, values, 'LineWidth', 1.2);
    grid on;
    ylabel(quantities{k, 3});
    if k == 1
      run_title(run, 'RWA wheels', quantities{k, 2});
    else
      title(quantities{k, 2}, 'Interpreter', 'none');
    end
    legend(arrayfun(@(w) sprintf('wheel %d', w), 1:wheels, 'UniformOutput', false), ...
           'Location', 'northeast');
  end
  xlabel('time [s]');
end

function safe_position(run)
  t = run.telemetry.t_s;
  position = run.summary.position;
  axes_names = {'X', 'Y'};
  for k = 1:2
    subplot(2, 1, k);
    plot(t, run.telemetry.([axes_names{k} '_m']), 'LineWidth', 1.2);
    hold on;
    plot(t([1, end]), position.target_m(k) * [1, 1], 'k-', 'LineWidth', 1);
    plot_band(t, position.target_m(k), position.band_m);
    hold off;
    grid on;
    ylabel([axes_names{k} ' [m]']);
    what = sprintf('%s on the table, settling %s in +-%g m', axes_names{k}, ...
                   seconds_text(position.settling_time_s), position.band_m);
    if k == 1
      run_title(run, 'SAFE position', what);
    else
      title(what, 'Interpreter', 'none');
    end
    legend('platform (estimate)', 'target', sprintf('+-%g m band', position.band_m), ...
           'Location', 'northeast');
  end
  xlabel('time [s]');
end

function safe_path(run)
  position = run.summary.position;
  plot(run.telemetry.X_m, run.telemetry.Y_m, 'LineWidth', 1.2);
  hold on;
  plot(position.start_m(1), position.start_m(2), 'o', 'MarkerSize', 8, 'LineWidth', 1.5);
  plot(position.target_m(1), position.target_m(2), 'x', 'MarkerSize', 10, 'LineWidth', 2);
  hold off;
  grid on;
  axis equal;
  xlabel('X [m]');
  ylabel('Y [m]');
  legend('platform (estimate)', 'start', 'target', 'Location', 'northeast');
  run_title(run, 'SAFE path', 'Estimated path on the table');
end

function formation_errors(run)
  t = run.telemetry.t_s;
  band = run.summary.converged_band_m;
  axes_names = {'x', 'y', 'z'};
  for k = 1:3
    subplot(3, 1, k);
    plot(t, run.telemetry.(['e' axes_names{k} '_m']), 'LineWidth', 1.2);
    hold on;
    plot_band(t, 0, band);
    hold off;
    grid on;
    ylabel(['e_' axes_names{k} ' [m]']);
    legend(['error ' axes_names{k}], sprintf('+-%g m band', band), 'Location', 'northeast');
    if k == 1
      run_title(run, 'Formation', 'Relative-position errors');
    end
  end
  xlabel('time [s]');
end

% The dashed settling band around a reference, drawn as one legend entry.
function plot_band(t, reference, band)
  plot([t(1), t(end), NaN, t(1), t(end)], reference + band * [1, 1, NaN, -1, -1], 'k--', ...
       'LineWidth', 1);
end

% telemetry columns of one quantity per wheel, in wheel order (wheel_speed_1_rad_s, ...).
function columns = wheel_columns(run, pattern)
  columns = {};
  while isfield(run.telemetry, sprintf(pattern, numel(columns) + 1))
    columns{end + 1} = sprintf(pattern, numel(columns) + 1);  %#ok<AGROW>
  end
end

function text = seconds_text(value)
  if isempty(value)
    text = 'never';  % summary.json null: the run did not settle
  else
    text = sprintf('%.2f s', value);
  end
end

% The first subplot's title: which figure of which run, then what the subplot shows.
function run_title(run, what, subplot_title)
  header = sprintf('%s - %s', what, run.name);
  if isfield(run.summary, 'profile')
    header = sprintf('%s, %s profile', header, run.summary.profile);
  end
  % One line: gnuplot, Octave's headless toolkit, cannot take a multi-line title.
  title([header ': ' subplot_title], 'Interpreter', 'none');
end

function name = visible(out_dir)
  if isempty(out_dir)
    name = 'on';
  else
    name = 'off';
  end
end

function write_png(fig, file)
  set(fig, 'PaperUnits', 'inches', 'PaperPosition', [0, 0, 12, 8]);
  if is_octave() && strcmp(graphics_toolkit(fig), 'gnuplot')
    print(fig, file, '-dpngcairo', '-r100');  % gnuplot's own PNG: no Ghostscript needed
  else
    print(fig, file, '-dpng', '-r100');
  end
  listing = dir(file);
  if isempty(listing) || listing.bytes == 0
    error('plot_run:write', 'plot_run: %s was not written', file);
  end
end

function octave = is_octave()
  octave = exist('OCTAVE_VERSION', 'builtin') ~= 0;
end
