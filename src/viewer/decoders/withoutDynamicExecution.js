// three's Basis Universal transcoder (examples/jsm/libs/basis/basis_transcoder.js, an Emscripten
// embind build) compiles its JavaScript bindings with the Function constructor, which a
// Content-Security-Policy without 'unsafe-eval' refuses: under the viewer's strict CSP every KTX2
// texture would fail (three.js issue 34389; the fix upstream is a rebuild with
// -sDYNAMIC_EXECUTION=0). Rather than allow 'unsafe-eval' on every page (issue 17), the viewer
// rewrites the two places that do it into closures that do what the generated code does, as
// Emscripten's DYNAMIC_EXECUTION=0 build would. Pure: text in, text out.

/* global throwBindingError, runDestructors, emval_returnValue -- names of the transcoder's scope */

/**
 * embind's function invoker (craftInvokerFunction; createJsInvoker's generated text, step by
 * step): check the argument count, convert `this` and the arguments to wire types, call, run the
 * destructors, convert the result back.
 */
function spmmInvoker(humanName, argTypes, isClassMethodFunc, returns, needsDestructorStack, invoker, fn) {
	const expected = argTypes.length - 2;
	return function (...args) {
		if (args.length !== expected) {
			throwBindingError(`function ${humanName} called with ${args.length} arguments, expected ${expected}`);
		}
		const destructors = needsDestructorStack ? [] : null;
		const wired = [];
		let thisWired;
		if (isClassMethodFunc) {
			thisWired = argTypes[1].toWireType(destructors, this);
			wired.push(thisWired);
		}
		const argsWired = args.map((arg, i) => argTypes[i + 2].toWireType(destructors, arg));
		const rv = invoker(fn, ...wired, ...argsWired);
		if (needsDestructorStack) runDestructors(destructors);
		else
			for (let i = isClassMethodFunc ? 1 : 2; i < argTypes.length; ++i) {
				const param = i === 1 ? thisWired : argsWired[i - 2];
				if (argTypes[i].destructorFunction !== null) argTypes[i].destructorFunction(param);
			}
		return returns ? argTypes[0].fromWireType(rv) : undefined;
	};
}

/** emval's method caller (__emval_get_method_caller's generated text): kind 0 call, 1 new. */
function spmmMethodCaller(retType, types, argCount, kind) {
	return (obj, func, destructorsRef, args) => {
		const list = kind === 0 ? [obj] : [];
		let offset = 0;
		for (let i = 0; i < argCount; ++i) {
			list.push(types[i].readValueFromPointer(args + offset));
			offset += types[i].argPackAdvance;
		}
		const rv = kind === 1 ? new func(...list) : func.call(...list);
		return retType.isVoid ? undefined : emval_returnValue(retType, destructorsRef, rv);
	};
}

/** [what the transcoder says, what it says instead] — each must occur exactly once. */
const REWRITES = [
	[
		"var invokerFn=newFunc(Function,args)(...closureArgs);",
		"var invokerFn=spmmInvoker(humanName,argTypes,isClassMethodFunc,returns,needsDestructorStack,cppInvokerFunc,cppTargetFunc);",
	],
	[
		"var invokerFunction=newFunc(Function,params)(...args);",
		"var invokerFunction=spmmMethodCaller(retType,types,argCount,kind);",
	],
	// The closures, in the scope of the functions that use them; named here, since a minifier
	// renames the functions of this module.
	[
		"function craftInvokerFunction(",
		`var spmmInvoker=${spmmInvoker};var spmmMethodCaller=${spmmMethodCaller};function craftInvokerFunction(`,
	],
];

/**
 * The transcoder's source without dynamic execution. Throws an Error naming the text it did not
 * find once (another build of the transcoder: check it, then update REWRITES).
 * @param {string} source - basis_transcoder.js
 * @returns {string}
 */
export function withoutDynamicExecution(source) {
	let result = source;
	for (const [from, to] of REWRITES) {
		const count = result.split(from).length - 1;
		if (count !== 1)
			throw new Error(
				`basis_transcoder.js: expected "${from}" once, found it ${count} times; not the build this viewer rewrites`,
			);
		result = result.replace(from, () => to);
	}
	if (/newFunc\(Function/.test(result))
		throw new Error("basis_transcoder.js: still calls newFunc(Function, …)");
	return result;
}
