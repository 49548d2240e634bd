// Open MCT view of the `events` stream: the events.log lines of the whole session, newest first.
import { getJson } from './console-api.js';

const MAX_LINES = 1000;
const severity = (text) => (/^(ERROR|WARN|INFO|DEBUG)\b/.exec(text) || [, 'INFO'])[1].toLowerCase();

function eventListView(stream) {
  let unsubscribe = () => {};
  return {
    async show(container) {
      // Open MCT owns the element's classes: the view lives in a root of its own.
      const root = document.createElement('div');
      root.className = 'hs-events';
      container.append(root);
      const list = document.createElement('ol');
      list.className = 'hs-events__list';
      root.append(list);
      const seen = new Set();
      // History and live samples may overlap and arrive out of order: each line once, by time.
      const add = (t, text) => {
        const key = `${t}|${text}`;
        if (seen.has(key)) return;
        seen.add(key);
        const item = document.createElement('li');
        item.className = `hs-events__item hs-events__item--${severity(text)}`;
        item.dataset.t = t;
        const time = document.createElement('span');
        time.className = 'hs-events__time';
        time.textContent = `${t.toFixed(2)} s`;
        const body = document.createElement('span');
        body.className = 'hs-events__text';
        body.textContent = text;
        item.append(time, body);
        const older = [...list.children].find((li) => Number(li.dataset.t) <= t);
        list.insertBefore(item, older || null);
        while (list.childElementCount > MAX_LINES) list.lastElementChild.remove();
      };
      unsubscribe = stream.subscribe('events', (s) => add(s.t, s.value));
      const answer = await getJson('/api/history', { keys: 'events', start: 0, end: 1e9 });
      for (const [t, text] of answer.samples.events || []) add(t, text);
    },
    destroy() { unsubscribe(); },
  };
}

export function eventListViewProvider(stream) {
  return {
    key: 'hilstation.events', name: 'Event list', cssClass: 'icon-list-view',
    canView: (d) => d.type === 'hilstation.events',
    view: () => eventListView(stream),
  };
}
