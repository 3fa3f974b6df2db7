// Prints one plain closing line, `N passed, N failed` (`, N skipped` when any were skipped),
// which CI reads: it does not recognise Playwright's own summary. Used next to the list reporter.
import type { FullResult, Reporter, Suite } from '@playwright/test/reporter';

export default class PlainReporter implements Reporter {
  private suite: Suite | undefined;

  onBegin(_config: unknown, suite: Suite): void {
    this.suite = suite;
  }

  onEnd(result: FullResult): void {
    let passed = 0;
    let failed = 0;
    let skipped = 0;
    for (const test of this.suite?.allTests() ?? []) {
      const outcome = test.outcome();
      if (outcome === 'expected' || outcome === 'flaky') passed += 1;
      else if (outcome === 'skipped') skipped += 1;
      else failed += 1;
    }
    // A run that broke before or outside the tests (a failed web server, an error in a spec
    // file) must not read as green.
    if (failed === 0 && result.status !== 'passed' && passed + skipped === 0) failed = 1;
    const tail = skipped > 0 ? `, ${skipped} skipped` : '';
    process.stdout.write(`\n${passed} passed, ${failed} failed${tail}\n`);
  }

  printsToStdio(): boolean {
    return false;
  }
}
