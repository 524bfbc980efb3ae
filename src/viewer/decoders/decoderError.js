/**
 * The Error of a glTF decoder that failed: it names the extension and the decoder, then the reason
 * (issue 17). The viewer puts the model's name in front (Viewer.loadModel). Decoders reject with
 * Errors, strings or worker messages ({error}); each gives its reason.
 * @param {string} extension - e.g. "KHR_draco_mesh_compression"
 * @param {string} decoder - e.g. "the Draco decoder"
 * @param {unknown} cause
 * @param {string} [what] - what went wrong ("failed", "could not be loaded")
 */
export function decoderError(extension, decoder, cause, what = "failed") {
	const reason =
		cause instanceof Error
			? cause.message
			: typeof cause === "string"
				? cause
				: typeof cause?.error === "string"
					? cause.error
					: typeof cause?.message === "string"
						? cause.message
						: String(cause);
	return new Error(`${extension}: ${decoder} ${what} (${reason})`, { cause });
}
