<?xml version="1.0" encoding="UTF-8"?>
<!-- The shape of the JUnit file ctest 3.25 writes (option output-junit), with skips for tests/tools/ctest_skips.py to judge. -->
<testsuite name="vpsc" tests="4" failures="0" disabled="0" skipped="2" hostname="" time="3" timestamp="2026-12-17T09:40:56">
	<testcase name="Solver.ConvergesFromRest" classname="Solver.ConvergesFromRest" time="0.5" status="run">
		<system-out>[  PASSED  ] 1 test.
</system-out>
	</testcase>
	<testcase name="two_hosts.follows_holds_on_a_cut_link_and_resumes_without_a_jump" classname="two_hosts.follows_holds_on_a_cut_link_and_resumes_without_a_jump" time="0.1" status="notrun">
		<skipped message="SKIP_RETURN_CODE=77"/>
		<system-out>two_hosts_netns: skipped: cannot create network namespaces and a veth pair
</system-out>
	</testcase>
	<testcase name="vpsc_bag.reference_reader_decodes_the_session" classname="vpsc_bag.reference_reader_decodes_the_session" time="0.1" status="notrun">
		<skipped message="SKIP_RETURN_CODE=77"/>
		<system-out>mcap-check: skipped: node is not installed
</system-out>
	</testcase>
	<testcase name="Params.Loads" classname="Params.Loads" time="0.1" status="run">
		<system-out>ok
</system-out>
	</testcase>
</testsuite>
