import puppeteer from "puppeteer-core";
import { findChromium } from "./findChromium.js";

// Headless Chromium with WebGL2 on the CPU through SwiftShader: Chromium no longer falls back to
// SwiftShader on its own (about M137 onwards), so ANGLE is told to use it. The network flags keep
// Chromium from calling home on a closed network; the colour profile keeps screenshots stable.
export const CHROMIUM_ARGS = Object.freeze([
	"--use-angle=swiftshader",
	"--enable-unsafe-swiftshader",
	"--no-sandbox",
	"--disable-background-networking",
	"--disable-component-update",
	"--no-first-run",
	"--disable-sync",
	"--force-color-profile=srgb",
]);

/**
 * Launches headless Chromium for the render command, the benchmarks and the browser tests.
 *
 * @param {{executablePath?: string, timeout?: number, userDataDir?: string, handleSignals?: boolean,
 *   protocolTimeout?: number}}
 *   [options] - the browser (default findChromium()); puppeteer's launch timeout in ms; the
 *   profile folder (default: one puppeteer makes in the temporary folder and removes on close,
 *   but not when the process is killed); whether puppeteer's own SIGINT, SIGTERM and SIGHUP
 *   handlers close the browser and exit (default true; the render command has its own); the
 *   longest one DevTools call may take in ms (puppeteer's default, 180 s, unless given: a
 *   benchmark's 1024-sample reference is one call)
 */
export function launchChromium({
	executablePath = findChromium(),
	timeout,
	userDataDir,
	handleSignals = true,
	protocolTimeout,
} = {}) {
	return puppeteer.launch({
		executablePath,
		headless: true,
		args: [...CHROMIUM_ARGS],
		timeout,
		userDataDir,
		handleSIGINT: handleSignals,
		handleSIGTERM: handleSignals,
		handleSIGHUP: handleSignals,
		...(protocolTimeout ? { protocolTimeout } : {}),
	});
}
