import { describe, expect, it } from "vitest";
import { decoderError } from "../../src/viewer/decoders/decoderError.js";

// A failing decoder's Error names the extension and the decoder, then the reason, whatever the
// decoder rejected with (issue 17): DRACOLoader's workers post {error}, KTX2Loader's strings.
describe("decoderError", () => {
	const draco = ["KHR_draco_mesh_compression", "the Draco decoder"];

	it("takes the reason from an Error, a string, a worker message or anything else", () => {
		const cause = new TypeError("bad buffer");
		const error = decoderError(...draco, cause);
		expect(error.message).toBe("KHR_draco_mesh_compression: the Draco decoder failed (bad buffer)");
		expect(error.cause).toBe(cause);
		expect(decoderError(...draco, "Not a Draco file").message).toContain("(Not a Draco file)");
		expect(decoderError(...draco, { type: "error", id: 3, error: "DRACO: bad header" }).message).toContain(
			"(DRACO: bad header)",
		);
		expect(decoderError(...draco, { message: "from a structured clone" }).message).toContain(
			"(from a structured clone)",
		);
		expect(decoderError(...draco, 42).message).toContain("(42)");
		expect(decoderError(...draco, undefined).message).toContain("(undefined)");
	});

	it("says what went wrong", () => {
		expect(
			decoderError("KHR_texture_basisu", "the Basis Universal transcoder", "404", "could not be loaded")
				.message,
		).toBe("KHR_texture_basisu: the Basis Universal transcoder could not be loaded (404)");
	});
});
