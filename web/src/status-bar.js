// The page's top bar: the session status (polled from /api/status once a second) and the command panel.
import { getJson, sendCommand } from './console-api.js';

// What each verb takes, by session kind (docs/console.md, "Commands").
const VERBS = {
  rwa: {
    fault: 'wheel1:bias=0.1   (the --fault grammar: TARGET:KIND[=VALUE][@START[-END]])',
    clear: 'wheel1 | link | board | all',
    target: 'euler X Y Z [deg, 3-2-1] | quat Q1 Q2 Q3 Q4 [scalar last]',
    mark: 'an operator note for events.log',
  },
  safe: {
    fault: 'valve3:fail   (the --fault grammar: TARGET:KIND[=VALUE][@START[-END]])',
    clear: 'valve3 | link | board | camera | all',
    target: 'X Y   [m on the table, from its centre]',
    mark: 'an operator note for events.log',
  },
};

const el = (tag, className, text) => {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
};

const faultText = (f) => (typeof f === 'string' ? f : f.spec ?? f.text ?? JSON.stringify(f));

export function startStatusBar(root, stream, first) {
  const status = el('div', 'hs-status');
  const fields = {};
  const labels = [['kind', 'kind'], ['config', 'config'], ['state', 'state'], ['t', 't'], ['faults', 'active faults']];
  for (const [key, label] of labels) {
    const field = el('span', `hs-status__field hs-status__field--${key}`);
    field.append(el('span', 'hs-status__label', label), (fields[key] = el('span', 'hs-status__value')));
    status.append(field);
  }
  const link = el('span', 'hs-status__link');
  status.append(link);

  const panel = el('form', 'hs-command');
  const hints = VERBS[first.kind] || VERBS.rwa;
  const verb = el('select', 'hs-command__verb');
  for (const v of Object.keys(hints)) verb.append(new Option(v, v));
  const argument = el('input', 'hs-command__argument');
  argument.placeholder = hints.fault;
  argument.spellcheck = false;
  const send = el('button', 'hs-command__send', 'Send');
  send.type = 'submit';
  const stop = el('button', 'hs-command__stop', 'STOP session');
  stop.type = 'button';
  const answer = el('output', 'hs-command__answer');
  panel.append(verb, argument, send, stop, answer);
  verb.onchange = () => { argument.placeholder = hints[verb.value]; argument.focus(); };

  const show = async (text) => {
    answer.className = 'hs-command__answer hs-command__answer--pending';
    answer.textContent = `${text} …`;
    const reply = await sendCommand(text);
    answer.className = `hs-command__answer hs-command__answer--${reply.ok ? 'ok' : 'error'}`;
    answer.textContent = reply.ok
      ? `✓ ${text}: accepted, effective at t = ${Number(reply.t_s).toFixed(2)} s`
      : `✗ ${text}: ${reply.error}`;
    return reply;
  };
  panel.onsubmit = (event) => {
    event.preventDefault();
    const text = `${verb.value} ${argument.value.trim()}`.trim();
    show(text).then((reply) => reply.ok && (argument.value = ''));
  };
  // Two clicks: the first arms the button for 4 s, the second sends `stop`.
  let armed = null;
  const disarm = () => {
    clearTimeout(armed);
    armed = null;
    stop.textContent = 'STOP session';
    stop.classList.remove('hs-command__stop--armed');
  };
  stop.onclick = () => {
    if (armed) {
      disarm();
      show('stop');
      return;
    }
    stop.textContent = 'Confirm STOP';
    stop.classList.add('hs-command__stop--armed');
    armed = setTimeout(disarm, 4000);
  };
  root.append(status, panel);

  const update = (s) => {
    fields.kind.textContent = s.kind.toUpperCase();
    fields.config.textContent = [s.config, s.configuration, s.profile, s.law].filter(Boolean).join(' · ');
    fields.state.textContent = s.state;
    fields.state.className = `hs-status__value hs-state hs-state--${s.state}`;
    fields.t.textContent = `${s.t_s.toFixed(1)} s` + (s.duration_s ? ` / ${s.duration_s.toFixed(0)} s` : '');
    const faults = s.faults_active || [];
    const chips = faults.map((f) => el('span', 'hs-fault', faultText(f)));
    fields.faults.replaceChildren(...(chips.length ? chips : [el('span', 'hs-dim', 'none')]));
  };
  const showLink = () => {
    const dropped = stream.dropped ? ` · ${stream.dropped} messages dropped` : '';
    link.textContent = stream.connected ? `live${dropped}` : 'no live link';
    link.className = `hs-status__link hs-status__link--${stream.connected ? 'up' : 'down'}`;
  };
  stream.onStateChange = showLink;
  showLink();
  update(first);
  setInterval(async () => {
    try {
      update(await getJson('/api/status'));
    } catch {
      fields.state.textContent = 'unreachable (session over?)';
      fields.state.className = 'hs-status__value hs-state hs-state--gone';
    }
  }, 1000);
}
