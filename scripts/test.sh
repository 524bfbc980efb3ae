#!/usr/bin/env bash
# Sets up what is missing (node modules, .venv, Chromium), then runs every check: linters and
# formatters, Python tests, JavaScript unit tests and browser end-to-end tests. Every layer runs
# even when an earlier one fails; the exit status is non-zero if any failed. Results (JUnit XML)
# go to test-results/, screenshot failures to tests/e2e/__output__/.
set -uo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --browser || exit 1
CHROME_PATH=$(cat .cache/chromium-path)
export CHROME_PATH

rm -rf test-results
mkdir -p test-results
failed=()
failed_args=()
# layer NAME REPORT COMMAND...: REPORT is the layer's JUnit file in test-results/, or - for none.
layer() {
	local name=$1 report=$2
	shift 2
	printf '\n== %s\n' "$name"
	local start=$SECONDS
	if "$@"; then
		printf '== %s: ok (%ds)\n' "$name" $((SECONDS - start))
	else
		printf '== %s: FAILED (%ds)\n' "$name" $((SECONDS - start))
		failed+=("$name")
		failed_args+=(--failed-layer "$report")
	fi
}

vitest() { node_modules/.bin/vitest run --project "$1" --reporter=default --reporter=junit \
	--outputFile.junit="test-results/vitest-$1.xml"; }

layer "python lint (ruff check)" - .venv/bin/ruff check .
layer "python format (ruff format --check)" - .venv/bin/ruff format --check .
layer "javascript lint and format (biome ci)" - node_modules/.bin/biome ci .
layer "python tests (pytest)" pytest.xml .venv/bin/python -m pytest tests/python -q --junitxml=test-results/pytest.xml
layer "javascript unit tests (vitest)" vitest-unit.xml vitest unit
layer "browser end-to-end tests (vitest, puppeteer, Chromium + SwiftShader)" vitest-e2e.xml vitest e2e
# The benchmark's quick mode, so that it cannot rot: one test, "it ran and wrote its JSON".
layer "benchmark, quick (npm run bench -- --quick)" bench-quick.xml node bench/bench.mjs --quick \
	--out test-results/bench-quick --junit test-results/bench-quick.xml
layer "filtering benchmark, quick (npm run bench:filtering -- --quick)" - \
	node bench/filtering/benchFiltering.mjs --quick --out test-results/bench-filtering-quick
layer "between-directions benchmark, quick (npm run bench:between -- --quick)" - \
	.venv/bin/python bench/between/between_bench.py --quick --out test-results/bench-between-quick
layer "environment benchmark, quick (npm run bench:environment -- --quick)" - \
	node bench/environment/benchEnvironment.mjs --quick --out test-results/bench-environment-quick
layer "loading benchmark, quick (npm run bench:loading -- --quick)" - \
	node bench/loading/benchLoading.mjs --quick --out test-results/bench-loading-quick

echo
[ ${#failed[@]} -eq 0 ] || printf 'failed layers: %s\n' "${failed[*]}"
node scripts/summarizeTests.mjs "${failed_args[@]}" test-results
[ ${#failed[@]} -eq 0 ]
