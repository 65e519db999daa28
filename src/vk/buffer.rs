//! Storage buffers allocated through gpu-allocator. Device-local buffers are filled through a staging
//! buffer (`Context::upload`) and read back the same way (`Context::read`); host-visible staging
//! buffers are mapped. Sizes above `maxStorageBufferRange` are refused with an error naming the limit.
use super::submit::lock;
use super::{vk_err, Cmd, Context, Device};
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::atomic::Ordering;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// Where a buffer lives and what it is for.
pub enum BufferUsage {
    /// Device-local storage buffer, also a transfer source and destination.
    Storage,
    /// Host-visible buffer for uploads.
    Upload,
    /// Host-visible buffer for readbacks.
    Readback,
    /// Device-local storage reached through its device address (needs bufferDeviceAddress), so it
    /// may exceed maxStorageBufferRange; bound as a descriptor, only its first
    /// maxStorageBufferRange bytes are seen.
    Addressed,
}

/// A buffer with its gpu-allocator allocation; freed on drop.
pub struct Buffer {
    pub(crate) raw: vk::Buffer,
    /// Size in bytes.
    pub size: u64,
    alloc: Option<Allocation>,
    /// bytes counted against the context's memory (the allocation's size)
    bytes: u64,
    dev: Arc<Device>,
}

impl Drop for Buffer {
    fn drop(&mut self) {
        let (raw, alloc, bytes) = (self.raw, self.alloc.take(), self.bytes);
        self.dev.retire(Box::new(move |d: &Device| {
            if let Some(a) = alloc {
                d.allocated.fetch_sub(bytes, Ordering::Relaxed);
                let _ = lock(&d.allocator).free(a);
            }
            unsafe { d.raw.destroy_buffer(raw, None) };
        }));
    }
}

impl Buffer {
    /// A buffer of `size` bytes; refused above maxStorageBufferRange.
    pub fn new(ctx: &Context, name: &str, size: u64, usage: BufferUsage) -> Result<Buffer> {
        let size = size.max(16);
        let limit = ctx.max_storage_buffer_range();
        if usage == BufferUsage::Storage && size > limit {
            return Err(Error::TooLarge(format!(
                "buffer '{name}' needs {size} bytes but the device's maxStorageBufferRange is {limit} bytes"
            )));
        }
        if usage == BufferUsage::Addressed && !ctx.dev.bda {
            return Err(Error::TooLarge(format!(
                "buffer '{name}' needs {size} bytes, above the device's maxStorageBufferRange of {limit} bytes, \
                 and the device has no buffer device addresses to reach it otherwise"
            )));
        }
        ctx.check_usable()?;
        let d = &ctx.dev;
        let flags = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST
            | vk::BufferUsageFlags::INDIRECT_BUFFER
            | if d.bda { vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS } else { vk::BufferUsageFlags::empty() }
            | if d.rt.is_some() {
                vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR
                    | vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR
                    | vk::BufferUsageFlags::SHADER_BINDING_TABLE_KHR
            } else {
                vk::BufferUsageFlags::empty()
            };
        let ci = vk::BufferCreateInfo::default().size(size).usage(flags).sharing_mode(vk::SharingMode::EXCLUSIVE);
        let raw = unsafe { d.raw.create_buffer(&ci, None) }.map_err(vk_err("vkCreateBuffer"))?;
        let req = unsafe { d.raw.get_buffer_memory_requirements(raw) };
        if let Err(e) = ctx.check_limit(&format!("buffer '{name}'"), req.size) {
            unsafe { d.raw.destroy_buffer(raw, None) };
            return Err(e);
        }
        let location = match usage {
            BufferUsage::Storage | BufferUsage::Addressed => MemoryLocation::GpuOnly,
            BufferUsage::Upload => MemoryLocation::CpuToGpu,
            BufferUsage::Readback => MemoryLocation::GpuToCpu,
        };
        let alloc = lock(&d.allocator).allocate(&AllocationCreateDesc {
            name,
            requirements: req,
            location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let alloc = match alloc {
            Ok(a) => a,
            Err(e) => {
                unsafe { d.raw.destroy_buffer(raw, None) };
                return Err(Error::OutOfMemory { what: format!("buffer '{name}' ({size} bytes)"), why: e.to_string() });
            }
        };
        if let Err(e) = unsafe { d.raw.bind_buffer_memory(raw, alloc.memory(), alloc.offset()) } {
            let _ = lock(&d.allocator).free(alloc);
            unsafe { d.raw.destroy_buffer(raw, None) };
            return Err(vk_err("vkBindBufferMemory")(e));
        }
        ctx.set_name(raw, name);
        d.allocated.fetch_add(req.size, Ordering::Relaxed);
        Ok(Buffer { raw, size, alloc: Some(alloc), bytes: req.size, dev: d.clone() })
    }

    /// The buffer's GPU address (devices with bufferDeviceAddress only).
    pub(crate) fn device_address(&self) -> u64 {
        unsafe { self.dev.raw.get_buffer_device_address(&vk::BufferDeviceAddressInfo::default().buffer(self.raw)) }
    }

    /// A device-local buffer holding `data`.
    pub fn from_slice<T: bytemuck::Pod>(ctx: &Context, name: &str, data: &[T]) -> Result<Buffer> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let b = Buffer::new(ctx, name, bytes.len() as u64, BufferUsage::Storage)?;
        ctx.upload(&b, bytes)?;
        Ok(b)
    }

    /// Writes `bytes` at the start of a host-visible (Upload) buffer; the caller orders it before
    /// the GPU reads it (a submission after this call does).
    pub(crate) fn write_mapped(&mut self, bytes: &[u8]) -> Result<()> {
        if bytes.len() as u64 > self.size {
            return Err(Error::Invalid(format!("{} bytes into a buffer of {}", bytes.len(), self.size)));
        }
        self.mapped()?[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    fn mapped(&mut self) -> Result<&mut [u8]> {
        self.alloc
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(|| Error::Gpu("buffer is not host-visible".into()))
    }
}

impl Context {
    /// Copies `bytes` into the start of `dst` through a staging buffer and waits.
    pub fn upload(&self, dst: &Buffer, bytes: &[u8]) -> Result<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        if bytes.len() as u64 > dst.size {
            return Err(Error::Invalid(format!("upload of {} bytes into a buffer of {}", bytes.len(), dst.size)));
        }
        let mut staging = Buffer::new(self, "staging upload", bytes.len() as u64, BufferUsage::Upload)?;
        staging.mapped()?[..bytes.len()].copy_from_slice(bytes);
        self.submit("upload", |cmd| {
            self.cmd_copy(cmd, &staging, dst, bytes.len() as u64);
            Ok(())
        })
    }

    /// Reads the first `len` bytes of `src` back to the host.
    pub fn read_bytes(&self, src: &Buffer, len: u64) -> Result<Vec<u8>> {
        let len = len.min(src.size);
        if len == 0 {
            return Ok(Vec::new());
        }
        let mut staging = Buffer::new(self, "staging readback", len, BufferUsage::Readback)?;
        self.submit("readback", |cmd| {
            self.cmd_copy(cmd, src, &staging, len);
            Ok(())
        })?;
        Ok(staging.mapped()?[..len as usize].to_vec())
    }

    /// Reads `count` elements of type T from the start of `src`.
    pub fn read<T: bytemuck::Pod>(&self, src: &Buffer, count: usize) -> Result<Vec<T>> {
        let bytes = self.read_bytes(src, (count * std::mem::size_of::<T>()) as u64)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// The bytes of a host-visible (Readback) buffer, after the GPU work that wrote it completed.
    pub fn read_mapped(&self, b: &Buffer) -> Result<Vec<u8>> {
        let a = b
            .alloc
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(|| Error::Gpu("buffer is not host-visible".into()))?;
        Ok(a.to_vec())
    }

    /// Records a copy of the first `len` bytes of `src` into `dst`.
    pub fn cmd_copy(&self, cmd: Cmd, src: &Buffer, dst: &Buffer, len: u64) {
        self.cmd_copy_at(cmd, (src, 0), (dst, 0), len);
    }

    /// Records a copy of `len` bytes of `src` from offset `src.1` into `dst` at offset `dst.1`.
    pub fn cmd_copy_at(&self, cmd: Cmd, src: (&Buffer, u64), dst: (&Buffer, u64), len: u64) {
        let r = [vk::BufferCopy { src_offset: src.1, dst_offset: dst.1, size: len }];
        unsafe { self.dev.raw.cmd_copy_buffer(cmd.0, src.0.raw, dst.0.raw, &r) };
    }

    /// Test hook (feature `test-hooks`): records one deliberately invalid command - a fill at an
    /// offset that is not a multiple of 4 (VUID-vkCmdFillBuffer-dstOffset-00025) - so tests can
    /// prove the validation layer listens.
    #[cfg(feature = "test-hooks")]
    pub fn plant_validation_fault(&self, cmd: Cmd, scratch: &Buffer) {
        unsafe { self.dev.raw.cmd_fill_buffer(cmd.0, scratch.raw, 2, 4, 0) };
    }

    /// Fills a whole buffer with a repeated 32-bit word (sentinels, clears).
    pub fn cmd_fill(&self, cmd: Cmd, dst: &Buffer, word: u32) {
        unsafe { self.dev.raw.cmd_fill_buffer(cmd.0, dst.raw, 0, vk::WHOLE_SIZE, word) };
    }
}

impl Context {
    /// Writes up to 64 KiB of `data` into the start of `dst` from inside the command buffer.
    pub fn cmd_update(&self, cmd: Cmd, dst: &Buffer, data: &[u8]) {
        debug_assert!(data.len() <= 65536 && data.len().is_multiple_of(4));
        unsafe { self.dev.raw.cmd_update_buffer(cmd.0, dst.raw, 0, data) };
    }
}
