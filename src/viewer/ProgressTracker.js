// One monotonic progress figure for a load of several files (issue 16: the app's bar went
// 41 % → 75 % → 11 %, one file's share after another's). Each task (a model, a material, the
// environment) reports its own {loaded, total} bytes; the figure is the bytes loaded over the
// bytes that will be fetched, and while some expected task does not know its size yet, its share is
// held back (the known tasks' fraction times known / expected). It never goes down, and it is 1
// only when every expected task has loaded all it said it would. Pure: no DOM, no WebGL.

export class ProgressTracker {
	/** @param {Iterable<string>} [expected] - the tasks the load will run (their sizes unknown yet) */
	constructor(expected = []) {
		this.tasks = new Map(); // key → {loaded, total}; total 0: not known yet
		for (const key of expected) this.tasks.set(key, { loaded: 0, total: 0 });
		this.value = 0;
	}

	/** Task `key` has `loaded` of `total` bytes (total 0 or absent: unknown); returns the figure. */
	update(key, loaded, total = 0) {
		const task = this.tasks.get(key) ?? { loaded: 0, total: 0 };
		task.total = Math.max(task.total, total, 0);
		task.loaded = Math.min(Math.max(task.loaded, loaded), task.total || loaded);
		this.tasks.set(key, task);
		return this.#figure();
	}

	/** Task `key` is done (whatever it had left: a shared file, a cached one). */
	finish(key) {
		const task = this.tasks.get(key) ?? { loaded: 0, total: 0 };
		task.total = Math.max(task.total, task.loaded, 1);
		task.loaded = task.total;
		this.tasks.set(key, task);
		return this.#figure();
	}

	#figure() {
		let loaded = 0;
		let total = 0;
		let known = 0;
		for (const task of this.tasks.values()) {
			if (!task.total) continue;
			known++;
			loaded += task.loaded;
			total += task.total;
		}
		const share = known ? (loaded / total) * (known / this.tasks.size) : 0;
		this.value = Math.max(this.value, Math.min(1, share));
		return this.value;
	}
}
