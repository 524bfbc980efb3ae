import { readFileSync } from "node:fs";
import vm from "node:vm";
import { describe, expect, it } from "vitest";
import { QUADRANT_COLORS, quadrantsKtx2 } from "../../scripts/models/compressModels.mjs";
import { withoutDynamicExecution } from "../../src/viewer/decoders/withoutDynamicExecution.js";

// three's Basis transcoder, rewritten to run without 'unsafe-eval' (issue 17; three.js issue
// 34389), run where code generation from strings is refused (a vm context, as a strict CSP
// refuses it in the browser) on a real ETC1S KTX2 file, decoded to the colours it was made of.
const LIBS = "node_modules/three/examples/jsm/libs/basis";
const source = readFileSync(`${LIBS}/basis_transcoder.js`, "utf8");
const wasmBinary = readFileSync(`${LIBS}/basis_transcoder.wasm`);
const RGBA32 = 13; // basis_universal's transcoder_texture_format cTFRGBA32

/** The BASIS module factory of `code`, evaluated where eval and new Function throw EvalError. */
function basisWithoutEval(code) {
	const context = vm.createContext(
		{ console, TextDecoder, setTimeout },
		{ codeGeneration: { strings: false, wasm: true } },
	);
	vm.runInContext(code, context);
	return vm.runInContext("BASIS", context);
}

describe("withoutDynamicExecution", () => {
	it("is needed: the transcoder as three ships it calls the Function constructor", async () => {
		await expect(basisWithoutEval(source)({ wasmBinary })).rejects.toThrow(/Code generation from strings/);
	});

	it("transcodes a KTX2 file without dynamic execution, to the colours it was made of", async () => {
		const rewritten = withoutDynamicExecution(source);
		expect(rewritten).not.toMatch(/newFunc\(Function/);
		const basis = await basisWithoutEval(rewritten)({ wasmBinary });
		basis.initializeBasis();
		const file = new basis.KTX2File(new Uint8Array(await quadrantsKtx2()));
		try {
			expect(file.isValid()).toBe(true);
			expect([file.getWidth(), file.getHeight(), file.getLevels()]).toEqual([64, 64, 7]);
			expect(file.startTranscoding()).toBe(1);
			const texels = new Uint8Array(file.getImageTranscodedSizeInBytes(0, 0, 0, RGBA32));
			expect(file.transcodeImage(texels, 0, 0, 0, RGBA32, 0, -1, -1)).toBe(1);
			const at = (x, y) => Array.from(texels.subarray(4 * (y * 64 + x), 4 * (y * 64 + x) + 3));
			const corners = {
				topLeft: at(8, 8),
				topRight: at(56, 8),
				bottomLeft: at(8, 56),
				bottomRight: at(56, 56),
			};
			for (const [key, rgb] of Object.entries(corners))
				rgb.forEach((value, c) => {
					expect(Math.abs(value - QUADRANT_COLORS[key][c]), `${key} channel ${c}`).toBeLessThanOrEqual(6);
				});
		} finally {
			file.close();
			file.delete();
		}
	});

	it("refuses another build of the transcoder, naming what it did not find", () => {
		expect(() => withoutDynamicExecution("var BASIS = () => {};")).toThrow(
			/basis_transcoder\.js: expected "var invokerFn=newFunc\(Function,args\)\(\.\.\.closureArgs\);" once, found it 0 times/,
		);
		const twice = source.replace(
			"function craftInvokerFunction(",
			"function craftInvokerFunction(){}function craftInvokerFunction(",
		);
		expect(() => withoutDynamicExecution(twice)).toThrow(/found it 2 times/);
	});
});
