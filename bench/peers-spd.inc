// Included before SPD's POV-Ray scenes by bench/peers.sh (+HI): the SPD protocol's
// recursion limit, stated rather than left to POV-Ray's defaults. The primary ray is
// level 1, as in rowtrace's --depth 5 and Tachyon's -raydepth 5; adc_bailout 0 turns
// off the adaptive depth cut-off.
global_settings { max_trace_level 5 adc_bailout 0 }
