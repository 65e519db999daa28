//! What a compiled compute shader needs of the device, read from its SPIR-V: the bytes of its
//! workgroup (shared) memory, with the specialization constants a pipeline is made with (an array
//! sized by the workgroup size grows with it). The limits check (`pipeline.rs`) compares this with
//! maxComputeSharedMemorySize before a pipeline is made, so the figure is never typed twice.
use std::collections::HashMap;

const OP_DECORATE: u32 = 71;
const DECORATION_SPEC_ID: u32 = 1;
const OP_TYPE_BOOL: u32 = 20;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const OP_CONSTANT: u32 = 43;
const OP_CONSTANT_COMPOSITE: u32 = 44;
const OP_SPEC_CONSTANT: u32 = 50;
const OP_SPEC_CONSTANT_COMPOSITE: u32 = 51;
const OP_SPEC_CONSTANT_OP: u32 = 52;
const OP_VARIABLE: u32 = 59;
const STORAGE_WORKGROUP: u32 = 4;

enum Const {
    Value(u64),
    Composite(Vec<u32>),
    Op(u32, Vec<u32>),
}

/// Bytes of workgroup memory the module declares, with specialization constants `spec`
/// (`(constant_id, value)`); `None` if the module cannot be read (then the driver's own check is
/// all there is).
pub(crate) fn shared_bytes(words: &[u32], spec: &[(u32, u32)]) -> Option<u64> {
    if words.len() < 5 || words[0] != 0x0723_0203 {
        return None;
    }
    let mut spec_ids: HashMap<u32, u32> = HashMap::new();
    let mut types: HashMap<u32, (u32, Vec<u32>)> = HashMap::new();
    let mut consts: HashMap<u32, Const> = HashMap::new();
    let mut vars: Vec<u32> = Vec::new();
    let mut i = 5;
    while i < words.len() {
        let (n, op) = ((words[i] >> 16) as usize, words[i] & 0xFFFF);
        if n == 0 || i + n > words.len() {
            return None;
        }
        let a = &words[i + 1..i + n];
        match op {
            OP_DECORATE if a.len() >= 3 && a[1] == DECORATION_SPEC_ID => {
                spec_ids.insert(a[0], a[2]);
            }
            OP_TYPE_BOOL | OP_TYPE_INT | OP_TYPE_FLOAT | OP_TYPE_VECTOR | OP_TYPE_MATRIX | OP_TYPE_ARRAY
            | OP_TYPE_STRUCT | OP_TYPE_POINTER
                if !a.is_empty() =>
            {
                types.insert(a[0], (op, a[1..].to_vec()));
            }
            OP_CONSTANT | OP_SPEC_CONSTANT if a.len() >= 3 => {
                consts.insert(a[1], Const::Value(a[2] as u64));
            }
            OP_CONSTANT_COMPOSITE | OP_SPEC_CONSTANT_COMPOSITE if a.len() >= 2 => {
                consts.insert(a[1], Const::Composite(a[2..].to_vec()));
            }
            OP_SPEC_CONSTANT_OP if a.len() >= 3 => {
                consts.insert(a[1], Const::Op(a[2], a[3..].to_vec()));
            }
            OP_VARIABLE if a.len() >= 3 && a[2] == STORAGE_WORKGROUP => vars.push(a[0]),
            _ => {}
        }
        i += n;
    }
    // specialization: a spec constant whose id is given takes the given value
    for (&result, &id) in &spec_ids {
        if let Some(&(_, v)) = spec.iter().find(|(sid, _)| *sid == id) {
            consts.insert(result, Const::Value(v as u64));
        }
    }
    let eval = |id: u32| -> Option<u64> { eval_const(&consts, id, 0) };
    let size_of = |t: u32| -> Option<u64> { type_size(&types, &eval, t, 0) };
    let mut total = 0u64;
    for ptr in vars {
        let (op, args) = types.get(&ptr)?;
        if *op != OP_TYPE_POINTER || args.len() < 2 {
            return None;
        }
        total += size_of(args[1])?;
    }
    Some(total)
}

fn eval_const(consts: &HashMap<u32, Const>, id: u32, depth: u32) -> Option<u64> {
    if depth > 32 {
        return None;
    }
    match consts.get(&id)? {
        Const::Value(v) => Some(*v),
        Const::Composite(_) => None,
        Const::Op(opcode, args) => {
            let arg = |k: usize| eval_const(consts, *args.get(k)?, depth + 1);
            match *opcode {
                // OpCompositeExtract: the workgroup size's x from gl_WorkGroupSize
                81 => match consts.get(args.first()?)? {
                    Const::Composite(parts) => eval_const(consts, *parts.get(*args.get(1)? as usize)?, depth + 1),
                    _ => None,
                },
                128 => Some(arg(0)?.wrapping_add(arg(1)?)),
                130 => Some(arg(0)?.wrapping_sub(arg(1)?)),
                132 => Some(arg(0)?.wrapping_mul(arg(1)?)),
                134 => arg(0)?.checked_div(arg(1)?),
                _ => None,
            }
        }
    }
}

fn type_size(
    types: &HashMap<u32, (u32, Vec<u32>)>,
    eval: &dyn Fn(u32) -> Option<u64>,
    t: u32,
    depth: u32,
) -> Option<u64> {
    if depth > 32 {
        return None;
    }
    let (op, a) = types.get(&t)?;
    let rec = |x: u32| type_size(types, eval, x, depth + 1);
    match *op {
        OP_TYPE_BOOL => Some(4),
        OP_TYPE_INT | OP_TYPE_FLOAT => Some(*a.first()? as u64 / 8),
        // (a vec3 takes the room of a vec4 in std430 arrays; the shaders declare none)
        OP_TYPE_VECTOR | OP_TYPE_MATRIX => Some(rec(*a.first()?)? * *a.get(1)? as u64),
        OP_TYPE_ARRAY => Some(rec(*a.first()?)? * eval(*a.get(1)?)?),
        OP_TYPE_STRUCT => a.iter().map(|&m| rec(m)).sum(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::shared_bytes;

    fn words(spv: &[u8]) -> Vec<u32> {
        ash::util::read_spv(&mut std::io::Cursor::new(spv)).unwrap()
    }

    #[test]
    fn shared_memory_is_read_from_the_spirv() {
        // the group split kernel: a 28 KiB sort area whatever its workgroup size
        let split = words(include_bytes!(concat!(env!("OUT_DIR"), "/build_split_b64.spv")));
        let s512 = shared_bytes(&split, &[(0, 512)]).unwrap();
        assert!((24 * 1024..=32 * 1024).contains(&s512), "{s512}");
        assert_eq!(shared_bytes(&split, &[(0, 128)]), Some(s512));
        // the subtree pass: four arrays of one word per thread (s_cost, s_cand, s_cand2, s_pos) grow with it
        let st = words(include_bytes!(concat!(env!("OUT_DIR"), "/build_subtree_count.spv")));
        let (a, b) = (shared_bytes(&st, &[(0, 32)]).unwrap(), shared_bytes(&st, &[(0, 128)]).unwrap());
        assert_eq!(b - a, 4 * 4 * (128 - 32), "{a} {b}");
        // the 3-pass scan: 256 uvec4 of shared memory
        let scan = words(include_bytes!(concat!(env!("OUT_DIR"), "/scan4_p2.spv")));
        assert_eq!(shared_bytes(&scan, &[]), Some(256 * 16));
        assert_eq!(shared_bytes(&[1, 2, 3], &[]), None);
    }

    mod all {
        include!(concat!(env!("OUT_DIR"), "/spirv_modules.rs"));
    }

    /// The operands of every OpCapability in the module.
    fn capabilities(words: &[u32]) -> Vec<u32> {
        let (mut v, mut i) = (Vec::new(), 5);
        while i < words.len() {
            let (n, op) = ((words[i] >> 16) as usize, words[i] & 0xFFFF);
            assert!(n > 0 && i + n <= words.len(), "malformed SPIR-V");
            if op == 17 {
                v.push(words[i + 1]);
            }
            i += n;
        }
        v
    }

    #[test]
    fn no_module_needs_an_optional_arithmetic_feature() {
        // Float16, Float64, Int64, Int16, Int8 (SPIR-V capability numbers): shaderFloat64 and the
        // rest are never enabled on the device, and pipelines made lazily would escape the
        // validation layer's check until a test happened to make them
        const OPTIONAL: [(u32, &str); 5] =
            [(9, "Float16"), (10, "Float64"), (11, "Int64"), (22, "Int16"), (39, "Int8")];
        assert!(all::MODULES.len() >= 30, "{} modules", all::MODULES.len());
        // the f64 trace kernels (trace_f64*: `trace=f64`, `f64prefetch`, ..., made only on a
        // device created with shaderFloat64, `Kernels::trace_named`) are the modules allowed it,
        // and must declare it: the scan sees it
        let mut found = Vec::new();
        let mut f64_modules = 0;
        for (name, spv) in all::MODULES {
            let caps = capabilities(&words(spv));
            assert!(!caps.is_empty(), "{name}: no capability read");
            if name.starts_with("trace_f64") {
                f64_modules += 1;
                assert!(caps.contains(&10), "{name} does not declare Float64: {caps:?}");
                continue;
            }
            for (c, what) in OPTIONAL {
                if caps.contains(&c) {
                    found.push(format!("{name}: {what}"));
                }
            }
        }
        assert!(found.is_empty(), "modules declaring optional capabilities: {found:?}");
        assert!(f64_modules >= 3, "{f64_modules} f64 trace modules");
    }

    #[test]
    fn every_subgroup_operation_a_module_uses_is_a_requirement() {
        // the GroupNonUniform* capabilities (SPIR-V numbers 61-68) against
        // `requirements().subgroup_operations`: a kernel using an operation the requirements do
        // not name would pass the device check and fail on a device without it
        use ash::vk::SubgroupFeatureFlags as F;
        let ops = [
            (61, F::BASIC),
            (62, F::VOTE),
            (63, F::ARITHMETIC),
            (64, F::BALLOT),
            (65, F::SHUFFLE),
            (66, F::SHUFFLE_RELATIVE),
            (67, F::CLUSTERED),
            (68, F::QUAD),
        ];
        let required = crate::vk::requirements().subgroup_operations;
        let mut used = F::empty();
        for (name, spv) in all::MODULES {
            for c in capabilities(&words(spv)) {
                if let Some(&(_, f)) = ops.iter().find(|o| o.0 == c) {
                    assert!(required.contains(f), "{name} uses {f:?}, which the requirements do not name");
                    used |= f;
                }
            }
        }
        // (and the requirements name nothing no module uses)
        assert_eq!(used, required, "subgroup operations used by the modules against those required");
    }
}
