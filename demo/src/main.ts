/**
 * The demo's entry: the menu of scenes and the one chosen by `?scene=` (default: characters).
 * Each scene is a module in ./scenes/ whose default export is a SceneDef (see ./app.ts); switching
 * scenes reloads the page with the other query.
 */
import './ui/status.js'; // window.__pendula and the error listeners, before anything can fail
import { run, type SceneDef } from './app.js';
import { reportError, status } from './ui/status.js';

const scenes: Record<string, { label: string; load: () => Promise<{ default: SceneDef }> }> = {
  characters: { label: 'characters', load: () => import('./scenes/characters.js') },
  mocap: { label: 'mocap', load: () => import('./scenes/mocap.js') },
  octopus: { label: 'octopus', load: () => import('./scenes/octopus.js') },
  cloth: { label: 'cloth', load: () => import('./scenes/cloth.js') },
  pendulums: { label: 'single pendulums', load: () => import('./scenes/pendulums.js') },
  ropes: { label: 'ropes', load: () => import('./scenes/ropes.js') },
  vrm: { label: 'VRM avatar', load: () => import('./scenes/vrm.js') },
};

const requested = new URLSearchParams(location.search).get('scene');
// An own key only: 'toString', 'constructor' or '__proto__' are in every object, not scenes.
const known = requested !== null && Object.prototype.hasOwnProperty.call(scenes, requested);
const current = known ? requested : 'characters';

const nav = document.querySelector<HTMLElement>('#scenes')!;
for (const [name, { label }] of Object.entries(scenes)) {
  const link = document.createElement('a');
  link.href = `?scene=${name}`;
  link.textContent = label;
  if (name === current) link.setAttribute('aria-current', 'page');
  nav.append(link);
}

if (requested !== null && !known) {
  const names = Object.keys(scenes).join(', ');
  status.notice = `There is no scene '${requested}' (the scenes: ${names}): showing ${current}.`;
  const note = document.createElement('p');
  note.className = 'notice';
  note.setAttribute('role', 'status');
  note.textContent = status.notice;
  nav.after(note);
}

scenes[current]!.load()
  .then((module) => run(module.default))
  .catch((err: unknown) => {
    reportError(err);
    console.error(err);
  });
