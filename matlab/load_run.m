function run = load_run(run_dir)
% LOAD_RUN  Read a hilstation run directory into a struct (MATLAB R2016b+ and GNU Octave 7+).
%
%   run = load_run(DIR)
%
%   DIR is a run directory written by `hilstation run` or `hilstation simulate`
%   (runs/<config>-<UTC time>/). The struct has:
%
%     run.dir        DIR as given
%     run.name       the directory's name
%     run.kind       'rwa', 'safe' or 'formation' (summary.kind)
%     run.telemetry  telemetry.csv as a struct of column vectors, one field per CSV
%                    column, in file order: run.telemetry.t_s, run.telemetry.euler_x_deg...
%                    (a struct, not a table, because Octave has no table; in MATLAB
%                    struct2table(run.telemetry) gives one)
%     run.units      the unit of each column, parsed from its name: run.units.euler_x_deg
%                    is 'deg', run.units.omega_e_x_rad_s 'rad/s'; '' for counts, flags and
%                    dimensionless columns (q1, rho, fault_flags)
%     run.summary    summary.json through jsondecode (JSON null becomes [])
%     run.events     events.log as a struct of column cell arrays / vectors, one entry per
%                    line: utc (wall clock, text), t_s (session time), level ('INFO',
%                    'WARN', 'ERROR'), source ('session', 'safe_stop'...) and text
%     run.config     struct with file (path of config.toml, the session file as used) and
%                    text (its contents); both '' when the run has no config.toml
%
%   A missing directory, telemetry.csv, summary.json or events.log is an error that
%   names the path. plot_run(run, OUT_DIR) draws the figures; docs/operator-guide.md,
%   "Results on the lab PC", walks through it.
%
%   Example:
%     run = load_run('runs/rwa_orthogonal3-20261218T010203Z');
%     plot(run.telemetry.t_s, run.telemetry.euler_x_deg);
%     run.summary.attitude.settling_time_s
%
%   See also PLOT_RUN.

  if ~ischar(run_dir) || ~exist(run_dir, 'dir')
    error('load_run:missing', 'load_run: no run directory %s', char(run_dir));
  end
  [~, name, ext] = fileparts(strip_separator(run_dir));
  run.dir = run_dir;
  run.name = [name ext];
  run.summary = read_summary(fullfile(run_dir, 'summary.json'));
  run.kind = run.summary.kind;
  [run.telemetry, run.units] = read_telemetry(fullfile(run_dir, 'telemetry.csv'));
  run.events = read_events(fullfile(run_dir, 'events.log'));
  run.config = struct('file', '', 'text', '');
  config_file = fullfile(run_dir, 'config.toml');
  if exist(config_file, 'file')
    run.config = struct('file', config_file, 'text', read_text(config_file));
  end
end

function text = read_text(file)
  fid = fopen(file, 'r');
  if fid < 0
    error('load_run:missing', 'load_run: cannot read %s', file);
  end
  text = fread(fid, Inf, '*char')';
  fclose(fid);
end

function summary = read_summary(file)
  text = read_text(file);
  try
    summary = jsondecode(text);
  catch failure
    error('load_run:summary', 'load_run: %s is not valid JSON: %s', file, failure.message);
  end
  if ~isstruct(summary) || ~isfield(summary, 'kind')
    error('load_run:summary', 'load_run: %s has no "kind": not a run summary', file);
  end
end

function folder = strip_separator(folder)
  while numel(folder) > 1 && any(folder(end) == '/\')
    folder = folder(1:end - 1);
  end
end

function [telemetry, units] = read_telemetry(file)
  fid = fopen(file, 'r');
  if fid < 0
    error('load_run:missing', 'load_run: cannot read %s', file);
  end
  header = fgetl(fid);
  if ~ischar(header)
    fclose(fid);
    error('load_run:telemetry', 'load_run: %s is empty', file);
  end
  names = strsplit(strtrim(header), ',');
  % One %f per column: a row cut short by a live session reads as NaN, not as garbage.
  values = textscan(fid, repmat('%f', 1, numel(names)), 'Delimiter', ',', ...
                    'CollectOutput', true);
  fclose(fid);
  values = values{1};
  telemetry = struct();
  units = struct();
  for k = 1:numel(names)
    telemetry.(names{k}) = values(:, k);
    units.(names{k}) = column_unit(names{k});
  end
end

% The unit of a telemetry column from its name's suffix (the project writes the unit last:
% wheel_speed_1_rad_s, torque_B_x_Nm, pose_age_ms). Longer suffixes first, so _rad_s is not
% read as _s.
function unit = column_unit(name)
  suffixes = {'_m2_s3', 'm2/s3'; '_rad_s', 'rad/s'; '_m_s', 'm/s'; '_deg', 'deg'; ...
              '_rad', 'rad'; '_Nm', 'N m'; '_us', 'us'; '_ms', 'ms'; '_mm', 'mm'; ...
              '_px', 'px'; '_Hz', 'Hz'; '_V', 'V'; '_N', 'N'; '_m', 'm'; '_s', 's'};
  unit = '';
  for k = 1:size(suffixes, 1)
    suffix = suffixes{k, 1};
    if numel(name) > numel(suffix) && strcmp(name(end - numel(suffix) + 1:end), suffix)
      unit = suffixes{k, 2};
      return;
    end
  end
end

% events.log lines: "2026-12-18T01:02:03.456Z t=12.340000 WARN source: text".
function events = read_events(file)
  lines = strsplit(read_text(file), {sprintf('\r\n'), sprintf('\n')});
  lines = lines(~cellfun(@isempty, lines));
  tokens = regexp(lines, '^(\S+) t=(\S+) (\w+) ([^:]+): (.*)$', 'tokens', 'once');
  unparsed = find(cellfun(@isempty, tokens), 1);
  if ~isempty(unparsed)
    error('load_run:events', 'load_run: %s line %d is not "UTC t=S LEVEL source: text": %s', ...
          file, unparsed, lines{unparsed});
  end
  fields = reshape([tokens{:}], 5, [])';  % one row per line, in either orientation of tokens
  events.utc = fields(:, 1);
  events.t_s = str2double(fields(:, 2));
  events.level = fields(:, 3);
  events.source = fields(:, 4);
  events.text = fields(:, 5);
end
