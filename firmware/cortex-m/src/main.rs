//! The core's reference run (`rockjoint_core::reference`) on a Cortex-M4F, bare metal.
//!
//! Prints `reference state_hash <hex>` and the static RAM the store takes by semihosting,
//! then exits qemu (status 0, or 1 on an error). The x86_64 hash of the same run is golden
//! in tests/tests/reference_run.rs; `.ci/run` compares the two.
//!
//! ```text
//! cd firmware/cortex-m && cargo run --release     # needs qemu-system-arm
//! ```

#![no_std]
#![no_main]

use core::mem::{size_of, MaybeUninit};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use rockjoint_core::reference;
use rockjoint_core::store::ArrayStore;

/// Capacities: particles, contacts, grid cells, crack events between drains (the same as
/// tests/tests/reference_run.rs; the reference run needs 198 particles and 644 cells).
type FirmwareStore = ArrayStore<256, 1024, 1024, 64>;

/// The simulation's whole memory, in .bss.
static mut STORE: MaybeUninit<FirmwareStore> = MaybeUninit::uninit();

#[entry]
fn main() -> ! {
    // SAFETY: main runs once, before anything else could touch STORE (no interrupts use it).
    let store: &'static mut FirmwareStore =
        unsafe { (*core::ptr::addr_of_mut!(STORE)).write(FirmwareStore::new()) };
    hprintln!("store {} bytes of static RAM", size_of::<FirmwareStore>());
    match reference::run(store, reference::STEPS) {
        Ok(hash) => {
            hprintln!("reference state_hash {:016x}", hash);
            debug::exit(debug::EXIT_SUCCESS);
        }
        Err(e) => {
            hprintln!("reference run failed: {:?}", e);
            debug::exit(debug::EXIT_FAILURE);
        }
    }
    loop {}
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}
