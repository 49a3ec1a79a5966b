/**
 * The demo's entry: a menu of scenes and the one chosen by `?scene=` (default: characters).
 * Each scene is a module that mounts itself on the #view canvas and the #panel when imported;
 * switching scenes reloads the page with the other query.
 */
const scenes = {
  characters: { label: 'characters', load: () => import('./scenes/characters.js') },
  pendulums: { label: 'single pendulums', load: () => import('./scenes/pendulums.js') },
};
type SceneName = keyof typeof scenes;

const requested = new URLSearchParams(location.search).get('scene');
const current: SceneName = requested !== null && requested in scenes ? (requested as SceneName) : 'characters';

const nav = document.querySelector<HTMLElement>('#scenes')!;
for (const [name, { label }] of Object.entries(scenes)) {
  const link = document.createElement('a');
  link.href = `?scene=${name}`;
  link.textContent = label;
  if (name === current) link.setAttribute('aria-current', 'page');
  nav.append(link);
}

scenes[current].load().catch((err: unknown) => {
  // A scene that mounted reports its own errors in its panel; this is for one that could not load.
  const panel = document.querySelector<HTMLElement>('#panel')!;
  if (!panel.hasChildNodes()) panel.textContent = `Could not load the scene '${current}': ${String(err)}`;
  throw err;
});
