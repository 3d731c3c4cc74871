// The instance of a flattened triangle id, from the scene's instance table, which the entry
// point binds as `instance_first` (`GpuScene`: per instance id, its first flattened triangle
// id, ascending, then the total). Shared by the resolve pass (the instance target) and the
// list fill (each hit's instance id).

// The instance drawing flattened triangle `id` < the total: the k with instance_first[k] <=
// id < instance_first[k + 1] (unique: a k with equal neighbours draws nothing), by bisection,
// which keeps instance_first[lo] <= id < instance_first[hi]: at most 32 halvings.
fn instance_of(id: u32) -> u32 {
    var lo = 0u;
    var hi = arrayLength(&instance_first) - 1u;
    while (hi - lo > 1u) {
        let mid = lo + (hi - lo) / 2u;
        if (instance_first[mid] <= id) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}
